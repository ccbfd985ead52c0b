#pragma once

#include <cstdint>

namespace tendril::services {

/// Nanoseconds on the system clock (for message stamps).
std::int64_t NowNanoseconds();
/// Seconds on a monotonic clock (for rates and timeouts).
double MonotonicSeconds();

}  // namespace tendril::services
