#include "server/rejection_log.hpp"

#include <spdlog/spdlog.h>

#include <chrono>

#include "common/log_escape.hpp"

namespace urbantoll::server {

void RejectionLog::log(service::EpochRejection reason, std::string_view vehicle, std::uint64_t seq) {
  PerReason& r = reasons_[static_cast<std::size_t>(reason)];
  const std::int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                               std::chrono::steady_clock::now().time_since_epoch())
                               .count();
  std::int64_t last = r.last_ns.load(std::memory_order_relaxed);
  if ((last != 0 && now - last < 1'000'000'000) ||
      !r.last_ns.compare_exchange_strong(last, now, std::memory_order_relaxed)) {
    r.suppressed.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  const std::uint64_t more = r.suppressed.exchange(0, std::memory_order_relaxed);
  // The id comes from the network: quoted and escaped, so that no id can forge a log line.
  spdlog::warn("epoch rejected ({}): vehicle \"{}\" seq {} ({} more with this reason not logged)",
               service::to_string(reason), service::log_escape(vehicle), seq, more);
}

}  // namespace urbantoll::server
