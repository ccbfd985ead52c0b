#include "tendril/services/supervision.h"

#include <atomic>
#include <chrono>
#include <cstdint>

#ifdef TENDRIL_HAVE_SYSTEMD
#include <systemd/sd-daemon.h>
#endif

namespace tendril::services {
namespace {

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Half the watchdog period in ns (0: no watchdog), read once.
std::int64_t FeedPeriodNs() {
  static const std::int64_t period = [] {
#ifdef TENDRIL_HAVE_SYSTEMD
    std::uint64_t usec = 0;
    if (sd_watchdog_enabled(0, &usec) > 0 && usec > 0) {
      return static_cast<std::int64_t>(usec) * 500;  // half, in ns
    }
#endif
    return std::int64_t{0};
  }();
  return period;
}

std::atomic<std::int64_t> next_feed_ns{0};

}  // namespace

void NotifyReady(const std::string& status) {
#ifdef TENDRIL_HAVE_SYSTEMD
  sd_notifyf(0, "READY=1\nSTATUS=%s", status.c_str());
#else
  (void)status;
#endif
  NotifyAlive();
}

void NotifyAlive() {
  const std::int64_t period = FeedPeriodNs();
  if (period == 0) return;
  const std::int64_t now = NowNs();
  std::int64_t next = next_feed_ns.load(std::memory_order_relaxed);
  if (now < next) return;
  // One thread feeds per period.
  if (!next_feed_ns.compare_exchange_strong(next, now + period)) return;
#ifdef TENDRIL_HAVE_SYSTEMD
  sd_notify(0, "WATCHDOG=1");
#endif
}

void NotifyStopping() {
#ifdef TENDRIL_HAVE_SYSTEMD
  sd_notify(0, "STOPPING=1");
#endif
}

bool SupervisionBuiltIn() {
#ifdef TENDRIL_HAVE_SYSTEMD
  return true;
#else
  return false;
#endif
}

}  // namespace tendril::services
