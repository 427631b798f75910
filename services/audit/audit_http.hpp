// The audit's read-only HTTP JSON API (cpp-httplib, its own threads): charges, explanations, chain
// verdicts, evidence shares, vehicles and trip reports, GET only; docs/audit.md lists the endpoints.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "audit/audit_queries.hpp"
#include "audit/trip_report.hpp"
#include "tolling/store/audit_reader.hpp"

namespace httplib {
class Server;
}

namespace urbantoll::audit {

struct AuditHttpOptions {
  std::string bind = "127.0.0.1";  // loopback unless the operator says otherwise
  int port = 0;                    // 0: any free port (see AuditHttpServer::port)
  /// Per answer. 10000 charges is ~10 MB of JSON: a client pages by day or vehicle beyond that.
  /// 36000 fixes (an hour at 10 Hz, ~11 MB) per explained trip; a longer one says it was cut.
  QueryLimits limits{10000, 36000};
  TripReportOptions report;
  std::string validate() const;
};

class AuditHttpServer {
 public:
  /// Binds and starts serving; throws std::runtime_error when it cannot bind, std::invalid_argument
  /// for invalid options. `reader` and `report_inputs` must outlive the server; the reader is used
  /// by one request at a time.
  AuditHttpServer(const store::AuditReader& reader, AuditHttpOptions options,
                  TripReportInputs report_inputs = {});
  ~AuditHttpServer();  // stops and joins
  AuditHttpServer(const AuditHttpServer&) = delete;
  AuditHttpServer& operator=(const AuditHttpServer&) = delete;

  int port() const { return port_; }

 private:
  void routes();

  const store::AuditReader& reader_;
  AuditHttpOptions options_;
  TripReportInputs report_inputs_;
  std::mutex reader_mutex_;
  std::unique_ptr<httplib::Server> http_;
  int port_ = 0;
  std::thread thread_;
};

}  // namespace urbantoll::audit
