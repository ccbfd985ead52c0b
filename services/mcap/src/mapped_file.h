#pragma once

// A read-only memory map of a whole file (internal to tendril_mcap).

#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace tendril::mcap::internal {

/// The bytes of a file, mapped read-only; unmapped when the last owner
/// goes away.
class MappedFile {
 public:
  /// Maps `path`. Throws McapError if it cannot be opened or mapped or is
  /// not a regular file.
  static std::shared_ptr<MappedFile> Open(const std::string& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  /// The file's bytes.
  std::span<const std::uint8_t> bytes() const {
    return {static_cast<const std::uint8_t*>(data_), size_};
  }

 private:
  MappedFile() = default;
  void* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace tendril::mcap::internal
