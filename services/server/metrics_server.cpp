#include "server/metrics_server.hpp"

#include <httplib.h>

#include <stdexcept>
#include <utility>

namespace urbantoll::server {

MetricsServer::MetricsServer(int port, std::function<std::string()> render, HealthCheck health)
    : http_(std::make_unique<httplib::Server>()) {
  http_->Get("/metrics", [render = std::move(render)](const httplib::Request&, httplib::Response& res) {
    res.set_content(render(), "text/plain; version=0.0.4; charset=utf-8");
  });
  http_->Get("/health", [health = std::move(health)](const httplib::Request&, httplib::Response& res) {
    const std::string why = health ? health() : std::string();
    res.status = why.empty() ? 200 : 503;
    res.set_content(why.empty() ? "ok\n" : "unhealthy: " + why + "\n", "text/plain; charset=utf-8");
  });
  if (!http_->bind_to_port("127.0.0.1", port))
    throw std::runtime_error("metrics: cannot bind 127.0.0.1:" + std::to_string(port));
  thread_ = std::thread([this] { http_->listen_after_bind(); });
}

MetricsServer::~MetricsServer() {
  http_->stop();
  if (thread_.joinable()) thread_.join();
}

}  // namespace urbantoll::server
