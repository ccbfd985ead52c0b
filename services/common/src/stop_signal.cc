#include "tendril/services/stop_signal.h"

#include <atomic>
#include <csignal>

namespace tendril::services {
namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free,
              "the signal handler needs a lock-free flag");

void OnSignal(int) { g_stop.store(true); }

}  // namespace

void InstallStopSignals() {
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
}

bool StopRequested() { return g_stop.load(); }
void RequestStop() { g_stop.store(true); }

}  // namespace tendril::services
