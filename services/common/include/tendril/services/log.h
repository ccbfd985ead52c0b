#pragma once

#include <string>

namespace tendril::services {

/// Names the program in every log line (call once, first thing in main).
void SetLogProgram(const std::string& program);

/// Writes one line "PROGRAM: text" to stderr, whole (one write, so lines
/// of several threads or processes sharing a log do not interleave).
void Log(const std::string& text);

/// printf-style Log.
void Logf(const char* format, ...) __attribute__((format(printf, 1, 2)));

}  // namespace tendril::services
