#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace tendril::mcap {

/// A malformed, truncated or unwritable MCAP file. what() names the byte
/// offset in the file where the problem was found (when there is one) and
/// what is wrong there.
class McapError : public std::runtime_error {
 public:
  /// An error at byte `offset` of the file.
  McapError(std::uint64_t offset, const std::string& what)
      : std::runtime_error("offset " + std::to_string(offset) + ": " + what),
        offset_(offset),
        has_offset_(true) {}
  /// An error not tied to a position (opening a file, a failed write).
  explicit McapError(const std::string& what)
      : std::runtime_error(what), offset_(0), has_offset_(false) {}

  /// The byte offset in the file the error refers to (0 without one).
  std::uint64_t offset() const { return offset_; }
  /// Whether the error refers to a byte offset.
  bool has_offset() const { return has_offset_; }

 private:
  std::uint64_t offset_;
  bool has_offset_;
};

}  // namespace tendril::mcap
