// AuditReader on an SQLite store file (read-only connection, schema version 4 required).
#pragma once

#include <memory>
#include <string>

#include "tolling/store/audit_reader.hpp"

namespace urbantoll::store {

/// Throws std::runtime_error naming the file when it cannot be opened or is not at version 4.
std::unique_ptr<AuditReader> open_sqlite_reader(const std::string& path);

}  // namespace urbantoll::store
