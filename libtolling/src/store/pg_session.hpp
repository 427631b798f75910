// A writer's PostgreSQL session: (re)connects on demand, runs one transaction, rolls back or drops
// a lost connection on failure, so the next attempt starts clean.
#pragma once

#include <functional>
#include <string>

#include "pg_connection.hpp"

namespace urbantoll::store {

class PgSession {
 public:
  PgSession(std::string url, const char* application);
  PGconn* get() const { return conn_.get(); }
  const std::string& where() const { return where_; }  // the redacted URL
  /// Connects when needed, then BEGIN, body, COMMIT; false with `error` set after a rollback (or
  /// after dropping a lost connection).
  bool transaction(const std::function<bool(std::string& error)>& body, std::string& error);

 private:
  bool connect(std::string& error);

  std::string url_, where_;
  const char* application_;
  PgConn conn_;
};

}  // namespace urbantoll::store
