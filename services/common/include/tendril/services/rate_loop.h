#pragma once

#include <chrono>

namespace tendril::services {

/// A fixed-rate loop on absolute deadlines of CLOCK_MONOTONIC: a period
/// that overran is not carried into the next (no drift), and a preemption
/// between reading the clock and sleeping costs no oversleep.
class RateLoop {
 public:
  /// Throws std::invalid_argument unless 0 < rate_hz <= 1e6.
  explicit RateLoop(double rate_hz);
  /// Sleeps until the next period starts; returns early (false) once a stop
  /// was requested (StopRequested), else true.
  bool Sleep();
  /// Lowers this thread's timer slack to 1 ns, so its wake-ups are not
  /// rounded up by the default 50 us (call from the looping thread).
  static void TightenTimerSlack();
  /// Puts the calling thread under SCHED_FIFO at `priority` (1-99) and locks
  /// the process's memory (mlockall, current and future pages), so other
  /// work on the computer (builds, perception, logging) neither delays its
  /// wake-ups nor page faults stall it. Threads made before the call keep
  /// their policy. Throws std::invalid_argument for a priority outside
  /// 1-99 and std::runtime_error naming the reason when the kernel refuses
  /// (without CAP_SYS_NICE or an RLIMIT_RTPRIO of at least `priority`,
  /// e.g. systemd's LimitRTPRIO=; RLIMIT_MEMLOCK for the lock).
  static void UseRealtimeScheduling(int priority);
  double period_s() const { return period_.count(); }

 private:
  std::chrono::duration<double> period_;
  std::chrono::steady_clock::time_point next_;
};

}  // namespace tendril::services
