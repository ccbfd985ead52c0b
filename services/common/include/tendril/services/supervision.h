#pragma once

#include <string>

// Supervision by systemd (Type=notify units with WatchdogSec, see
// deploy/systemd/). Without libsystemd at build time, or outside a unit (no
// NOTIFY_SOCKET), every call does nothing.

namespace tendril::services {

/// Tells systemd that the service is up (READY=1) with a one-line status.
void NotifyReady(const std::string& status);

/// Feeds systemd's watchdog (WATCHDOG=1), at most once per half of the
/// unit's WatchdogSec; otherwise a clock read and a compare, cheap enough
/// for a 500 Hz loop. Call it from the service's main loop, so that a loop
/// that hangs stops feeding it. Thread-safe.
void NotifyAlive();

/// Tells systemd that the service is stopping (STOPPING=1).
void NotifyStopping();

/// True when this build talks to systemd (libsystemd was found).
bool SupervisionBuiltIn();

}  // namespace tendril::services
