#include "tendril/services/rate_loop.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <time.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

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

void RateLoop::UseRealtimeScheduling(int priority) {
  if (priority < 1 || priority > 99) {
    throw std::invalid_argument(
        "a SCHED_FIFO priority must be from 1 to 99, not " +
        std::to_string(priority));
  }
  sched_param param{};
  param.sched_priority = priority;
  const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (err != 0) {
    throw std::runtime_error(
        "cannot run the loop under SCHED_FIFO priority " +
        std::to_string(priority) + ": " + std::strerror(err) +
        (err == EPERM ? " (needs CAP_SYS_NICE or an RLIMIT_RTPRIO of at "
                        "least the priority: ulimit -r, systemd's "
                        "LimitRTPRIO=)"
                      : ""));
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    const int e = errno;
    throw std::runtime_error(
        std::string("cannot lock the executor's memory (mlockall): ") +
        std::strerror(e) +
        (e == ENOMEM || e == EPERM
             ? " (needs CAP_IPC_LOCK or a larger RLIMIT_MEMLOCK: ulimit -l, "
               "systemd's LimitMEMLOCK=)"
             : ""));
  }
}

}  // namespace tendril::services
