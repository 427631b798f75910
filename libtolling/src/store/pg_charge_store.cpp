// PgChargeStore: per batch, one join of the batch's keys against the charges finds the stored
// duplicates (their rows kept for the callback), the others are chained in append order and
// inserted by multi-row INSERTs; all in one transaction, retried whole.
#include "tolling/store/pg_charge_store.hpp"

#include <map>
#include <tuple>

#include "batch_writer.hpp"
#include "chain_tips.hpp"
#include "pg_rows.hpp"
#include "pg_session.hpp"

namespace urbantoll::store {
namespace {

using charging::ChargeRecord;

// Rows per statement: 16 parameters a row, 1000 rows stay well under libpq's 65535 parameters.
constexpr std::size_t kRowsPerStatement = 1000;
constexpr int kKeyColumns = 7;  // batch position and the six key columns

using Key = std::tuple<std::string_view, std::string_view, std::string_view, std::int64_t, std::string_view,
                       charging::Evidence>;
Key key_of(const ChargeRecord& r) { return {r.vehicle, r.trip, r.zone, r.start_ns, r.band, r.evidence}; }

std::string find_sql(int rows) {
  static const std::vector<std::string> casts = {"::bigint", "::text", "::text", "::text",
                                                 "::bigint", "::text", "::text"};
  return std::string("SELECT k.i, ") +
         "c.vehicle, c.zone, c.trip, c.start_ns, c.end_ns, c.distance_m, c.amount_minor, c.currency, "
         "c.evidence, "
         "c.status, c.band, c.vehicle_class, c.detail_json, c.chain_index, c.prev_hash, c.hash FROM "
         "(VALUES " +
         values_list(rows, kKeyColumns, casts) +
         ") AS k(i, vehicle, trip, zone, start_ns, band, evidence) JOIN charges c ON c.vehicle = k.vehicle "
         "AND "
         "c.trip = k.trip AND c.zone = k.zone AND c.start_ns = k.start_ns AND c.band = k.band AND "
         "c.evidence = k.evidence";
}

std::string insert_sql(int rows) {
  return std::string("INSERT INTO charges(") + kChargeColumns + ") VALUES " +
         values_list(rows, kChargeColumnCount);
}

}  // namespace

struct PgChargeStore::Impl {
  using Batch = BatchWriter<ChargeRecord>::Batch;
  PgSession session;
  ChainTips tips;
  BatchWriter<ChargeRecord> writer;

  Impl(const std::string& url, ChargeStoreOptions options)
      : session(url, "urbantoll-charges"),
        writer(session.where(), std::move(options),
               [this](auto& batch, bool want, auto& existing, std::string& err) {
                 return write(batch, want, existing, err);
               }) {
    writer.start();
  }

  // Marks found[i] for the rows of firsts[begin..end) already stored, keeping their stored rows.
  bool find_stored(const Batch& batch, const std::vector<std::size_t>& firsts, std::size_t begin,
                   std::size_t end, std::vector<bool>& found, std::vector<ChargeRecord>& stored,
                   std::string& error) {
    PgParams params;
    for (std::size_t k = begin; k < end; ++k) {
      const ChargeRecord& r = batch[firsts[k]].record;
      params.add(static_cast<std::int64_t>(firsts[k]));
      params.add(r.vehicle);
      params.add(r.trip);
      params.add(r.zone);
      params.add(r.start_ns);
      params.add(r.band);
      params.add(std::string(charging::to_string(r.evidence)));
    }
    PgResult res =
        pg_exec(session.get(), find_sql(static_cast<int>(end - begin)), params, session.where(), error);
    if (!res) return false;
    for (int row = 0; row < PQntuples(res.get()); ++row) {
      const auto i = static_cast<std::size_t>(pg_int(res.get(), row, 0));
      found[i] = true;
      read_pg_charge(res.get(), row, 1, stored[i]);
    }
    return true;
  }

  bool load_tip(const std::string& vehicle, ChainTip& tip, std::string& error) {
    PgParams params;
    params.add(vehicle);
    PgResult res =
        pg_exec(session.get(),
                "SELECT chain_index, hash FROM charges WHERE vehicle = $1 ORDER BY chain_index DESC LIMIT 1",
                params, session.where(), error);
    if (!res) return false;
    if (PQntuples(res.get()) > 0) {
      tip.index = static_cast<std::uint64_t>(pg_int(res.get(), 0, 0));
      tip.hash = pg_text(res.get(), 0, 1);
    }
    return true;
  }

  bool insert_new(Batch& batch, const std::vector<std::size_t>& fresh, std::string& error) {
    for (std::size_t b = 0; b < fresh.size(); b += kRowsPerStatement) {
      const std::size_t end = std::min(fresh.size(), b + kRowsPerStatement);
      PgParams params;
      for (std::size_t k = b; k < end; ++k) add_charge_params(params, batch[fresh[k]].record);
      if (!pg_exec(session.get(), insert_sql(static_cast<int>(end - b)), params, session.where(), error))
        return false;
    }
    return true;
  }

  bool body(Batch& batch, const std::vector<std::size_t>& firsts, std::vector<bool>& found,
            std::vector<ChargeRecord>& stored, std::string& error) {
    for (std::size_t b = 0; b < firsts.size(); b += kRowsPerStatement)
      if (!find_stored(batch, firsts, b, std::min(firsts.size(), b + kRowsPerStatement), found, stored,
                       error))
        return false;
    std::vector<std::size_t> fresh;
    for (const std::size_t i : firsts) {
      if (found[i]) continue;
      ChainTip* tip = nullptr;
      const auto load = [&](const std::string& v, ChainTip& t) { return load_tip(v, t, error); };
      if (!tips.tip(batch[i].record.vehicle, load, tip)) return false;
      ChainTips::link(batch[i].record, *tip);
      batch[i].inserted = true;
      fresh.push_back(i);
    }
    return insert_new(batch, fresh, error);
  }

  bool write(Batch& batch, bool want_existing, std::vector<ChargeRecord>& existing, std::string& error) {
    std::map<Key, std::size_t> first_of;
    std::vector<std::size_t> firsts, dup_of(batch.size(), batch.size());
    for (std::size_t i = 0; i < batch.size(); ++i) {
      batch[i].inserted = false;
      const auto [it, fresh] = first_of.emplace(key_of(batch[i].record), i);
      if (fresh)
        firsts.push_back(i);
      else
        dup_of[i] = it->second;
    }
    std::vector<bool> found(batch.size(), false);
    std::vector<ChargeRecord> stored(batch.size());
    const bool ok =
        session.transaction([&](std::string& err) { return body(batch, firsts, found, stored, err); }, error);
    if (!ok) {
      tips.discard();
      return false;
    }
    tips.commit();
    if (!want_existing) return true;
    for (std::size_t i = 0; i < batch.size(); ++i) {
      if (batch[i].inserted) continue;
      const std::size_t j = dup_of[i] < batch.size() ? dup_of[i] : i;
      existing.push_back(j != i && batch[j].inserted ? batch[j].record : stored[j]);
    }
    return true;
  }
};

PgChargeStore::PgChargeStore(const std::string& url, ChargeStoreOptions options)
    : impl_(std::make_unique<Impl>(url, std::move(options))) {}
PgChargeStore::~PgChargeStore() { impl_->writer.stop(); }

void PgChargeStore::append(charging::ChargeRecord record) { impl_->writer.append(std::move(record)); }
bool PgChargeStore::flush(std::chrono::milliseconds timeout) { return impl_->writer.flush(timeout); }
std::uint64_t PgChargeStore::stored() const { return impl_->writer.stored(); }
std::uint64_t PgChargeStore::duplicates() const { return impl_->writer.duplicates(); }
std::uint64_t PgChargeStore::failed() const { return impl_->writer.failed(); }
StoreHealth PgChargeStore::health() const { return impl_->writer.health(); }

}  // namespace urbantoll::store
