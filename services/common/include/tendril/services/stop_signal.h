#pragma once

namespace tendril::services {

/// Makes SIGINT and SIGTERM request a clean stop (see StopRequested).
void InstallStopSignals();
/// True once SIGINT/SIGTERM arrived or RequestStop() was called.
bool StopRequested();
/// Asks every loop that polls StopRequested() to end.
void RequestStop();

}  // namespace tendril::services
