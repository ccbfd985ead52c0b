#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace tendril::mcap {

/// CRC-32 as MCAP uses it (ISO-HDLC / zlib: reflected polynomial 0xEDB88320,
/// initial value and final XOR 0xFFFFFFFF), computed incrementally by
/// zlib. Feeding bytes in any split gives the same value as
/// feeding them at once.
class Crc32 {
 public:
  /// Adds `size` bytes at `data` to the running checksum.
  void Update(const void* data, std::size_t size);
  /// Adds a span of bytes to the running checksum.
  void Update(std::span<const std::uint8_t> bytes) {
    Update(bytes.data(), bytes.size());
  }
  /// The checksum of every byte added so far (0 for none).
  std::uint32_t Value() const { return state_ ^ 0xFFFFFFFFu; }
  /// Starts over, as if no byte had been added.
  void Reset() { state_ = 0xFFFFFFFFu; }

 private:
  std::uint32_t state_ = 0xFFFFFFFFu;
};

/// The CRC-32 of one byte range.
std::uint32_t ComputeCrc32(const void* data, std::size_t size);

}  // namespace tendril::mcap
