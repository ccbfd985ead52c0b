#pragma once

// Chunk compression for MCAP: "zstd", "lz4" (LZ4 frame format) and ""
// (none). Internal to tendril_mcap.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

struct ZSTD_CCtx_s;
struct ZSTD_DCtx_s;

namespace tendril::mcap::internal {

/// Whether `compression` is one this library reads and writes.
bool IsKnownCompression(const std::string& compression);

/// Throws McapError naming `offset` (the chunk's file offset) if a chunk
/// with this compression and uncompressed size cannot be decompressed: an
/// unknown compression or a size over the 4 GiB limit. Decompress checks
/// this first.
void CheckChunkHeader(const std::string& compression,
                      std::uint64_t uncompressed_size, std::uint64_t offset);

/// Compresses chunk records, reusing its zstd context between calls.
class Compressor {
 public:
  /// `zstd_level` is used for "zstd"; lz4 uses its default (fast) level.
  explicit Compressor(int zstd_level);
  ~Compressor();
  Compressor(const Compressor&) = delete;
  Compressor& operator=(const Compressor&) = delete;

  /// Appends `input` compressed with `compression` to `out`. Throws
  /// McapError for an unknown compression or a library failure.
  void Compress(const std::string& compression,
                std::span<const std::uint8_t> input,
                std::vector<std::uint8_t>* out);

 private:
  int zstd_level_;
  ZSTD_CCtx_s* zstd_ = nullptr;
};

/// Decompresses chunk records, reusing its zstd context between calls.
class Decompressor {
 public:
  Decompressor();
  ~Decompressor();
  Decompressor(const Decompressor&) = delete;
  Decompressor& operator=(const Decompressor&) = delete;

  /// Replaces `out` with `input` decompressed, which must be exactly
  /// `uncompressed_size` bytes. Throws McapError naming `offset` (the
  /// chunk's file offset) for an unknown compression, corrupt data or a
  /// size mismatch.
  void Decompress(const std::string& compression,
                  std::span<const std::uint8_t> input,
                  std::uint64_t uncompressed_size, std::uint64_t offset,
                  std::vector<std::uint8_t>* out);

 private:
  ZSTD_DCtx_s* zstd_ = nullptr;
};

}  // namespace tendril::mcap::internal
