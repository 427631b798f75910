// Transactions over a connection that may be lost and re-established between attempts.
#include "pg_session.hpp"

#include <stdexcept>

#include "tolling/store/store_url.hpp"

namespace urbantoll::store {

PgSession::PgSession(std::string url, const char* application)
    : url_(std::move(url)), where_(redact_db_url(url_)), application_(application) {
  conn_ = pg_connect(url_, application_);
  migrate_pg_schema(conn_.get(), where_);
}

bool PgSession::connect(std::string& error) {
  if (conn_ && PQstatus(conn_.get()) == CONNECTION_OK) return true;
  try {
    conn_ = pg_connect(url_, application_);
    return true;
  } catch (const std::exception& e) {
    conn_.reset();
    error = e.what();
    return false;
  }
}

bool PgSession::transaction(const std::function<bool(std::string& error)>& body, std::string& error) {
  if (!connect(error)) return false;
  bool ok = static_cast<bool>(pg_exec(conn_.get(), "BEGIN", where_, error));
  ok = ok && body(error);
  ok = ok && static_cast<bool>(pg_exec(conn_.get(), "COMMIT", where_, error));
  if (ok) return true;
  if (PQstatus(conn_.get()) != CONNECTION_OK) {
    conn_.reset();  // reconnect at the next attempt
  } else if (PQtransactionStatus(conn_.get()) != PQTRANS_IDLE) {
    PgResult(PQexec(conn_.get(), "ROLLBACK"));
  }
  return false;
}

}  // namespace urbantoll::store
