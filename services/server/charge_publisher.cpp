#include "server/charge_publisher.hpp"

#include <algorithm>
#include <string>

namespace urbantoll::server {
namespace {

/// A bounded IDL string (string<N>) takes at most N characters: longer text is cut, never refused
/// by the serializer mid-publish. The store keeps the full text.
std::string bounded(const std::string& s, std::size_t n) { return s.substr(0, std::min(n, s.size())); }

}  // namespace

void to_dds(const charging::ChargeRecord& r, dds::ChargeEvent& out) {
  out.vehicle_id(bounded(r.vehicle, 32));
  out.zone(bounded(r.zone, 64));
  out.trip(bounded(r.trip, 32));
  out.start_ns(r.start_ns);
  out.end_ns(r.end_ns);
  out.distance_m(r.distance_m);
  out.amount_minor(r.amount_minor);
  out.currency(bounded(r.currency, 8));
  out.evidence(charging::to_string(r.evidence));
  out.status(charging::to_string(r.status));
  out.band(bounded(r.band, 48));
  out.vehicle_class(bounded(r.vehicle_class, 32));
  out.chain_index(r.chain_index);
  out.hash(bounded(r.hash, 64));
}

bool ChargePublisher::publish(const charging::ChargeRecord& record) {
  dds::ChargeEvent e;
  to_dds(record, e);
  std::lock_guard lock(mutex_);
  return writer_->write(&e);
}

}  // namespace urbantoll::server
