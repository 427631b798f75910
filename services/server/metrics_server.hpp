// GET /metrics (Prometheus text) and GET /health (200 "ok", or 503 with the reasons) on
// 127.0.0.1:<port> (cpp-httplib, its own thread).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <thread>

namespace httplib {
class Server;
}

namespace urbantoll::server {

class MetricsServer {
 public:
  /// Why the server is unhealthy; empty when it is healthy.
  using HealthCheck = std::function<std::string()>;
  /// Binds 127.0.0.1:port (throws std::runtime_error when it cannot) and serves `render()`.
  MetricsServer(int port, std::function<std::string()> render, HealthCheck health = {});
  ~MetricsServer();  // stops and joins
  MetricsServer(const MetricsServer&) = delete;
  MetricsServer& operator=(const MetricsServer&) = delete;

 private:
  std::unique_ptr<httplib::Server> http_;
  std::thread thread_;
};

}  // namespace urbantoll::server
