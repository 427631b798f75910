#include "audit/audit_http.hpp"

#include <httplib.h>

#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <utility>

namespace urbantoll::audit {
namespace {

using nlohmann::json;

/// A request the API refuses with 400: the message says which parameter and why.
class BadRequest : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

void send_json(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(-1, ' ', false, json::error_handler_t::replace) + "\n", "application/json");
}

void send_error(httplib::Response& res, int status, const std::string& what) {
  send_json(res, status, {{"error", what}, {"status", status}});
}

/// The query's parameters, each at most once and each one the endpoint knows.
std::map<std::string, std::string> parameters(const httplib::Request& req,
                                              const std::set<std::string>& known) {
  std::map<std::string, std::string> out;
  for (const auto& [name, value] : req.params) {
    if (!known.contains(name)) throw BadRequest("unknown parameter '" + name.substr(0, 64) + "'");
    if (!out.emplace(name, value).second) throw BadRequest("parameter '" + name + "' given twice");
  }
  return out;
}

std::optional<std::string> optional_param(const std::map<std::string, std::string>& p, const char* name) {
  const auto it = p.find(name);
  if (it == p.end() || it->second.empty()) return std::nullopt;  // "vehicle=" means no filter
  return it->second;
}

std::string required_param(const std::map<std::string, std::string>& p, const char* name) {
  const auto v = optional_param(p, name);
  if (!v) throw BadRequest(std::string("parameter '") + name + "' is required");
  return *v;
}

}  // namespace

std::string AuditHttpOptions::validate() const {
  if (port < 0 || port > 65535) return "port " + std::to_string(port) + " out of 0..65535";
  if (bind.empty()) return "empty bind address";
  if (std::string why = limits.validate(); !why.empty()) return why;
  return report.validate();
}

AuditHttpServer::AuditHttpServer(const store::AuditReader& reader, AuditHttpOptions options,
                                 TripReportInputs report_inputs)
    : reader_(reader),
      options_(std::move(options)),
      report_inputs_(std::move(report_inputs)),
      http_(std::make_unique<httplib::Server>()) {
  if (const std::string why = options_.validate(); !why.empty())
    throw std::invalid_argument("audit http: " + why);
  routes();
  port_ = options_.port == 0 ? http_->bind_to_any_port(options_.bind)
                             : (http_->bind_to_port(options_.bind, options_.port) ? options_.port : -1);
  if (port_ <= 0)
    throw std::runtime_error("audit http: cannot bind " + options_.bind + ":" +
                             std::to_string(options_.port));
  thread_ = std::thread([this] { http_->listen_after_bind(); });
}

AuditHttpServer::~AuditHttpServer() {
  http_->stop();
  if (thread_.joinable()) thread_.join();
}

void AuditHttpServer::routes() {
  // Every GET answers through `guarded`: one reader call at a time, bad parameters 400, the rest 500.
  const auto get = [this](const std::string& pattern,
                          std::function<void(const httplib::Request&, httplib::Response&)> handler) {
    http_->Get(pattern,
               [this, handler = std::move(handler)](const httplib::Request& req, httplib::Response& res) {
                 try {
                   const std::lock_guard lock(reader_mutex_);
                   handler(req, res);
                 } catch (const std::invalid_argument& e) {  // BadRequest and the queries' validation
                   send_error(res, 400, e.what());
                 } catch (const std::exception& e) {
                   send_error(res, 500, e.what());
                 }
               });
  };
  get("/v1/charges", [this](const httplib::Request& req, httplib::Response& res) {
    const auto p = parameters(req, {"vehicle", "zone", "day", "trip"});
    store::ChargeQuery q;
    q.vehicle = optional_param(p, "vehicle");
    q.zone = optional_param(p, "zone");
    q.day = optional_param(p, "day");
    q.trip = optional_param(p, "trip");
    send_json(res, 200, to_json(list_charges(reader_, q, options_.limits)));
  });
  get("/v1/charges/explain", [this](const httplib::Request& req, httplib::Response& res) {
    const auto p = parameters(req, {"vehicle", "trip", "zone"});
    const auto e = explain_trip(reader_, required_param(p, "vehicle"), required_param(p, "trip"),
                                optional_param(p, "zone"), options_.limits);
    if (e.charges.empty()) return send_error(res, 404, "no charge for this vehicle and trip");
    send_json(res, 200, to_json(e));
  });
  get("/v1/chains/verify", [this](const httplib::Request& req, httplib::Response& res) {
    const auto p = parameters(req, {"vehicle"});
    send_json(res, 200, to_json(verify_chains(reader_, optional_param(p, "vehicle"))));
  });
  get("/v1/integrity", [this](const httplib::Request& req, httplib::Response& res) {
    parameters(req, {});
    send_json(res, 200, to_json(integrity(reader_, options_.limits)));
  });
  get("/v1/vehicles", [this](const httplib::Request& req, httplib::Response& res) {
    parameters(req, {});
    send_json(res, 200, {{"vehicles", reader_.vehicles()}});
  });
  get(R"(/v1/trips/([^/]+)/([^/]+)/report\.html)",
      [this](const httplib::Request& req, httplib::Response& res) {
        parameters(req, {});
        const auto e =
            explain_trip(reader_, req.matches[1].str(), req.matches[2].str(), std::nullopt, options_.limits);
        if (e.charges.empty()) return send_error(res, 404, "no charge for this vehicle and trip");
        res.status = 200;
        res.set_content(render_trip_report(e, report_inputs_, options_.report), "text/html; charset=utf-8");
      });
  const auto refuse = [](const httplib::Request&, httplib::Response& res) {
    if (!res.has_header("Allow")) res.set_header("Allow", "GET");
    send_error(res, 405, "read-only API: GET only");
  };
  http_->Post(".*", refuse);
  http_->Put(".*", refuse);
  http_->Patch(".*", refuse);
  http_->Delete(".*", refuse);
  http_->Options(".*", refuse);
  // Also where httplib refuses a request before routing (a POST without Content-Length is its 400):
  // whatever else is wrong with it, a method other than GET is not allowed here.
  http_->set_error_handler([refuse](const httplib::Request& req, httplib::Response& res) {
    if (req.method != "GET" && req.method != "HEAD") return refuse(req, res);
    if (res.body.empty())
      send_error(res, res.status,
                 res.status == 404 ? "no such endpoint: " + req.path.substr(0, 128) : "bad request");
  });
}

}  // namespace urbantoll::audit
