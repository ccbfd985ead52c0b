#include "tendril/services/rate_loop.h"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>

namespace tendril::services {
namespace {

// The kB of locked memory /proc reports for this process.
long LockedKb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmLck:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

bool MayUseFifo(int priority) {
  rlimit limit{};
  return geteuid() == 0 ||
         (getrlimit(RLIMIT_RTPRIO, &limit) == 0 &&
          limit.rlim_cur >= static_cast<rlim_t>(priority));
}

TEST(RateLoop, RefusesRatesOutsideItsRange) {
  EXPECT_THROW(RateLoop(0.0), std::invalid_argument);
  EXPECT_THROW(RateLoop(-5.0), std::invalid_argument);
  EXPECT_THROW(RateLoop(2e6), std::invalid_argument);
  EXPECT_DOUBLE_EQ(RateLoop(500.0).period_s(), 0.002);
}

TEST(UseRealtimeScheduling, RefusesPrioritiesOutsideOneTo99) {
  EXPECT_THROW(RateLoop::UseRealtimeScheduling(0), std::invalid_argument);
  EXPECT_THROW(RateLoop::UseRealtimeScheduling(100), std::invalid_argument);
}

TEST(UseRealtimeScheduling, ChangesTheCallingThreadOnlyOrSaysWhyNot) {
  // In a thread of its own, so the test process keeps its policy; another
  // thread started before must keep SCHED_OTHER.
  pthread_t main_thread = pthread_self();
  int policy = -1, other_policy = -1, priority = -1;
  std::string error;
  std::thread worker([&] {
    try {
      RateLoop::UseRealtimeScheduling(10);
    } catch (const std::runtime_error& e) {
      error = e.what();
    }
    sched_param p{};
    pthread_getschedparam(pthread_self(), &policy, &p);
    priority = p.sched_priority;
    sched_param q{};
    pthread_getschedparam(main_thread, &other_policy, &q);
  });
  worker.join();
  if (MayUseFifo(10)) {
    EXPECT_EQ(error, "");
    EXPECT_EQ(policy, SCHED_FIFO);
    EXPECT_EQ(priority, 10);
    EXPECT_EQ(other_policy, SCHED_OTHER);
    EXPECT_GT(LockedKb(), 0) << "mlockall should have locked the pages";
    munlockall();
  } else {
    EXPECT_NE(error.find("SCHED_FIFO priority 10"), std::string::npos)
        << error;
    EXPECT_NE(error.find("RLIMIT_RTPRIO"), std::string::npos) << error;
    EXPECT_EQ(policy, SCHED_OTHER);
  }
}

}  // namespace
}  // namespace tendril::services
