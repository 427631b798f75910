// Charge and fix rows to and from SQLite statements (the column lists the store and the audit
// reader share).
#pragma once

#include "sqlite_connection.hpp"
#include "store_columns.hpp"
#include "tolling/charging/charge_record.hpp"
#include "tolling/store/fix_store.hpp"

namespace urbantoll::store {

/// Binds the 16 charge columns to parameters first..first+15 (text bound SQLITE_STATIC: `r` must
/// outlive the step).
void bind_charge(sqlite3_stmt* st, int first, const charging::ChargeRecord& r);
/// Reads the 16 charge columns from column `first` on; false when evidence or status is not a
/// known name (the record is then as read, with the enum left at its default).
bool read_charge(sqlite3_stmt* st, int first, charging::ChargeRecord& r);
/// Reads the 27 fix columns from column `first` on.
void read_fix(sqlite3_stmt* st, int first, FixRecord& r);

}  // namespace urbantoll::store
