// Charge and fix rows to PostgreSQL text parameters and back from results; the multi-row
// VALUES lists the batched statements use.
#pragma once

#include <string>

#include "pg_connection.hpp"
#include "store_columns.hpp"
#include "tolling/charging/charge_record.hpp"
#include "tolling/store/fix_store.hpp"

namespace urbantoll::store {

void add_fix_params(PgParams& p, const FixRecord& r);
void add_charge_params(PgParams& p, const charging::ChargeRecord& r);
/// Reads kFixColumnCount columns from `first` on.
void read_pg_fix(const PGresult* res, int row, int first, FixRecord& r);
/// Reads kChargeColumnCount columns from `first` on; false for unknown evidence/status names.
bool read_pg_charge(const PGresult* res, int row, int first, charging::ChargeRecord& r);

/// "($1, ..., $k), ($k+1, ...), ..." for `rows` rows of `columns` parameters; `casts`, when not
/// empty, gives each column's "::type" suffix.
std::string values_list(int rows, int columns, const std::vector<std::string>& casts = {});

}  // namespace urbantoll::store
