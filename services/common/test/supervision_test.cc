// NotifyReady/NotifyAlive against a fake systemd: a datagram socket named by
// NOTIFY_SOCKET, with WATCHDOG_USEC as a unit's WatchdogSec sets it. Checks
// the messages and that the watchdog is fed at most once per half period
// however often NotifyAlive() is called, and again after that.

#include "tendril/services/supervision.h"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

namespace tendril::services {
namespace {

// Every datagram waiting on `fd`.
std::vector<std::string> Drain(int fd) {
  std::vector<std::string> out;
  char buf[512];
  for (;;) {
    const ssize_t n = recv(fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n <= 0) break;
    out.emplace_back(buf, static_cast<size_t>(n));
  }
  return out;
}

TEST(SupervisionTest, ReadyThenWatchdogAtMostTwicePerPeriod) {
  if (!SupervisionBuiltIn()) GTEST_SKIP() << "built without libsystemd";
  const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  const std::string path =
      "/tmp/tendril_notify_" + std::to_string(getpid()) + ".sock";
  unlink(path.c_str());
  path.copy(addr.sun_path, sizeof addr.sun_path - 1);
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  setenv("NOTIFY_SOCKET", path.c_str(), 1);
  setenv("WATCHDOG_USEC", "400000", 1);  // 0.4 s: fed every 0.2 s
  unsetenv("WATCHDOG_PID");

  NotifyReady("testing");
  std::vector<std::string> got = Drain(fd);
  ASSERT_GE(got.size(), 1u);
  EXPECT_EQ(got[0], "READY=1\nSTATUS=testing");
  // NotifyReady feeds the watchdog once too.
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1], "WATCHDOG=1");

  // 0.1 s of a tight loop: no new feed (the next is due at 0.2 s).
  const auto start = std::chrono::steady_clock::now();
  long calls = 0;
  while (std::chrono::steady_clock::now() - start <
         std::chrono::milliseconds(100)) {
    NotifyAlive();
    ++calls;
  }
  EXPECT_GT(calls, 1000);
  EXPECT_TRUE(Drain(fd).empty());
  // Past the half period, the next call feeds it once.
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  NotifyAlive();
  NotifyAlive();
  got = Drain(fd);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], "WATCHDOG=1");

  NotifyStopping();
  got = Drain(fd);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], "STOPPING=1");
  close(fd);
  unlink(path.c_str());
}

}  // namespace
}  // namespace tendril::services
