#include "tendril/services/rate_loop.h"

#include <sys/prctl.h>
#include <time.h>

#include <cerrno>
#include <cmath>
#include <stdexcept>

#include "tendril/services/stop_signal.h"

namespace tendril::services {

RateLoop::RateLoop(double rate_hz) {
  if (!(rate_hz > 0.0 && rate_hz <= 1e6)) {
    throw std::invalid_argument("a rate must be in (0, 1e6] Hz");
  }
  period_ = std::chrono::duration<double>(1.0 / rate_hz);
  next_ = std::chrono::steady_clock::now();
}

bool RateLoop::Sleep() {
  next_ +=
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(period_);
  const auto now = std::chrono::steady_clock::now();
  if (next_ <
      now - std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                period_)) {
    next_ = now;  // More than a period late: start afresh, no burst.
  }
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                      next_.time_since_epoch())
                      .count();
  const timespec ts{static_cast<time_t>(ns / 1000000000),
                    static_cast<long>(ns % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) ==
             EINTR &&
         !StopRequested()) {
  }
  return !StopRequested();
}

void RateLoop::TightenTimerSlack() {
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
}

}  // namespace tendril::services
