#pragma once

// Bounds-checked little-endian parsing of MCAP primitives (internal to
// tendril_mcap). Every read past the end throws McapError naming the file
// offset of the field.

#include <cstdint>
#include <map>
#include <span>
#include <string>

#include "tendril/mcap/mcap_error.h"

namespace tendril::mcap::internal {

/// A cursor over `bytes`, whose first byte is at file offset `base` (used
/// only in error messages); `what` names the record being parsed.
class ByteReader {
 public:
  ByteReader(std::span<const std::uint8_t> bytes, std::uint64_t base,
             const char* what)
      : bytes_(bytes), base_(base), what_(what) {}

  std::uint8_t U8() { return static_cast<std::uint8_t>(Le(1, "uint8")); }
  std::uint16_t U16() { return static_cast<std::uint16_t>(Le(2, "uint16")); }
  std::uint32_t U32() { return static_cast<std::uint32_t>(Le(4, "uint32")); }
  std::uint64_t U64() { return Le(8, "uint64"); }
  std::span<const std::uint8_t> Bytes(std::uint64_t n, const char* field) {
    Need(n, field);
    auto out = bytes_.subspan(pos_, n);
    pos_ += n;
    return out;
  }
  std::string String(const char* field) {
    const std::uint32_t n = U32();
    auto b = Bytes(n, field);
    return std::string(b.begin(), b.end());
  }
  std::map<std::string, std::string> StringMap(const char* field) {
    const std::uint32_t n = U32();
    auto inner = Sub(n, field);
    std::map<std::string, std::string> m;
    while (!inner.AtEnd()) {
      std::string k = inner.String(field);
      m[k] = inner.String(field);
    }
    return m;
  }
  std::map<std::uint16_t, std::uint64_t> U16U64Map(const char* field) {
    const std::uint32_t n = U32();
    auto inner = Sub(n, field);
    std::map<std::uint16_t, std::uint64_t> m;
    while (!inner.AtEnd()) {
      const std::uint16_t k = inner.U16();
      m[k] = inner.U64();
    }
    return m;
  }
  /// A reader over the next `n` bytes, which this reader skips.
  ByteReader Sub(std::uint64_t n, const char* field) {
    const std::uint64_t at = offset();
    return ByteReader(Bytes(n, field), at, what_);
  }
  std::span<const std::uint8_t> Rest() {
    auto out = bytes_.subspan(pos_);
    pos_ = bytes_.size();
    return out;
  }
  bool AtEnd() const { return pos_ == bytes_.size(); }
  std::uint64_t remaining() const { return bytes_.size() - pos_; }
  /// The file offset of the next byte.
  std::uint64_t offset() const { return base_ + pos_; }

 private:
  void Need(std::uint64_t n, const char* field) {
    if (n > bytes_.size() - pos_) {
      throw McapError(offset(),
                      std::string(what_) + " record too short for " + field +
                          " (needs " + std::to_string(n) + " bytes, " +
                          std::to_string(bytes_.size() - pos_) + " left)");
    }
  }
  std::uint64_t Le(int n, const char* field) {
    Need(n, field);
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= std::uint64_t{bytes_[pos_ + i]} << (8 * i);
    pos_ += n;
    return v;
  }

  std::span<const std::uint8_t> bytes_;
  std::uint64_t base_;
  const char* what_;
  std::size_t pos_ = 0;
};

}  // namespace tendril::mcap::internal
