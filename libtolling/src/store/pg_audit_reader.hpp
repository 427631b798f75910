// AuditReader on a PostgreSQL store (its own connection, schema version 4 required).
#pragma once

#include <memory>
#include <string>

#include "tolling/store/audit_reader.hpp"

namespace urbantoll::store {

/// Throws std::runtime_error naming the URL (password redacted) when it cannot connect or the
/// schema is not at version 4.
std::unique_ptr<AuditReader> open_pg_reader(const std::string& url);

}  // namespace urbantoll::store
