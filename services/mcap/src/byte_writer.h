#pragma once

// Little-endian serialization of MCAP's primitive types into a byte vector
// (internal to tendril_mcap).

#include <cstdint>
#include <cstring>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace tendril::mcap::internal {

/// Appends MCAP primitives (little-endian integers, uint32-prefixed strings
/// and maps) to a byte vector it does not own.
class ByteWriter {
 public:
  explicit ByteWriter(std::vector<std::uint8_t>* out) : out_(out) {}

  void U8(std::uint8_t v) { out_->push_back(v); }
  void U16(std::uint16_t v) { Le(v, 2); }
  void U32(std::uint32_t v) { Le(v, 4); }
  void U64(std::uint64_t v) { Le(v, 8); }
  void Bytes(const void* data, std::size_t size) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    out_->insert(out_->end(), p, p + size);
  }
  void Bytes(std::span<const std::uint8_t> b) { Bytes(b.data(), b.size()); }
  void String(const std::string& s) {
    U32(static_cast<std::uint32_t>(s.size()));
    Bytes(s.data(), s.size());
  }
  void StringMap(const std::map<std::string, std::string>& m) {
    std::uint64_t size = 0;
    for (const auto& [k, v] : m) size += 8 + k.size() + v.size();
    U32(static_cast<std::uint32_t>(size));
    for (const auto& [k, v] : m) {
      String(k);
      String(v);
    }
  }
  void U16U64Map(const std::map<std::uint16_t, std::uint64_t>& m) {
    U32(static_cast<std::uint32_t>(m.size() * 10));
    for (const auto& [k, v] : m) {
      U16(k);
      U64(v);
    }
  }
  /// Starts a record: writes the opcode and a length placeholder; returns
  /// the position to pass to EndRecord.
  std::size_t BeginRecord(std::uint8_t opcode) {
    U8(opcode);
    const std::size_t at = out_->size();
    U64(0);
    return at;
  }
  /// Fills in the length of the record begun at `at`.
  void EndRecord(std::size_t at) { PutU64At(at, out_->size() - at - 8); }
  void PutU64At(std::size_t at, std::uint64_t v) {
    for (int i = 0; i < 8; ++i) (*out_)[at + i] = (v >> (8 * i)) & 0xFFu;
  }
  std::size_t size() const { return out_->size(); }

 private:
  void Le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) out_->push_back((v >> (8 * i)) & 0xFFu);
  }
  std::vector<std::uint8_t>* out_;
};

}  // namespace tendril::mcap::internal
