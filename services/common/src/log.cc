#include "tendril/services/log.h"

#include <unistd.h>

#include <cstdarg>
#include <cstdio>
#include <vector>

namespace tendril::services {
namespace {

std::string& Program() {
  static std::string program = "tendril";
  return program;
}

}  // namespace

void SetLogProgram(const std::string& program) { Program() = program; }

void Log(const std::string& text) {
  const std::string line = Program() + ": " + text + "\n";
  size_t done = 0;
  while (done < line.size()) {
    const ssize_t n =
        ::write(STDERR_FILENO, line.data() + done, line.size() - done);
    if (n <= 0) return;  // Nowhere to log to: nothing else to do.
    done += static_cast<size_t>(n);
  }
}

void Logf(const char* format, ...) {
  va_list args;
  va_start(args, format);
  va_list copy;
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, format, copy);
  va_end(copy);
  std::vector<char> buf(n > 0 ? n + 1 : 1, '\0');
  if (n > 0) std::vsnprintf(buf.data(), buf.size(), format, args);
  va_end(args);
  Log(buf.data());
}

}  // namespace tendril::services
