#include "compression.h"

#include <lz4frame.h>
#include <zstd.h>

#include "tendril/mcap/mcap_error.h"

namespace tendril::mcap::internal {
namespace {

// No chunk may claim more than this when decompressed; it bounds what a
// corrupt size field can make the reader allocate.
constexpr std::uint64_t kMaxUncompressed = std::uint64_t{1} << 32;

}  // namespace

bool IsKnownCompression(const std::string& compression) {
  return compression.empty() || compression == "zstd" || compression == "lz4";
}

void CheckChunkHeader(const std::string& compression,
                      std::uint64_t uncompressed_size, std::uint64_t offset) {
  if (!IsKnownCompression(compression)) {
    throw McapError(offset, "chunk uses unknown compression '" + compression +
                                "' (known: zstd, lz4, none)");
  }
  if (uncompressed_size > kMaxUncompressed) {
    throw McapError(offset, "chunk claims an uncompressed size of " +
                                std::to_string(uncompressed_size) +
                                " bytes, more than the 4 GiB limit");
  }
}

Compressor::Compressor(int zstd_level)
    : zstd_level_(zstd_level), zstd_(ZSTD_createCCtx()) {
  if (zstd_ == nullptr) throw McapError("zstd: cannot create a context");
}

Compressor::~Compressor() { ZSTD_freeCCtx(zstd_); }

void Compressor::Compress(const std::string& compression,
                          std::span<const std::uint8_t> input,
                          std::vector<std::uint8_t>* out) {
  const std::size_t at = out->size();
  if (compression.empty()) {
    out->insert(out->end(), input.begin(), input.end());
  } else if (compression == "zstd") {
    out->resize(at + ZSTD_compressBound(input.size()));
    const std::size_t n =
        ZSTD_compressCCtx(zstd_, out->data() + at, out->size() - at,
                          input.data(), input.size(), zstd_level_);
    if (ZSTD_isError(n)) {
      throw McapError(std::string("zstd compression failed: ") +
                      ZSTD_getErrorName(n));
    }
    out->resize(at + n);
  } else if (compression == "lz4") {
    LZ4F_preferences_t prefs{};
    prefs.frameInfo.contentSize = input.size();
    out->resize(at + LZ4F_compressFrameBound(input.size(), &prefs));
    const std::size_t n = LZ4F_compressFrame(
        out->data() + at, out->size() - at, input.data(), input.size(), &prefs);
    if (LZ4F_isError(n)) {
      throw McapError(std::string("lz4 compression failed: ") +
                      LZ4F_getErrorName(n));
    }
    out->resize(at + n);
  } else {
    throw McapError("unknown compression '" + compression +
                    "' (known: zstd, lz4, none)");
  }
}

Decompressor::Decompressor() : zstd_(ZSTD_createDCtx()) {
  if (zstd_ == nullptr) throw McapError("zstd: cannot create a context");
}

Decompressor::~Decompressor() { ZSTD_freeDCtx(zstd_); }

void Decompressor::Decompress(const std::string& compression,
                              std::span<const std::uint8_t> input,
                              std::uint64_t uncompressed_size,
                              std::uint64_t offset,
                              std::vector<std::uint8_t>* out) {
  CheckChunkHeader(compression, uncompressed_size, offset);
  if (compression.empty()) {
    if (input.size() != uncompressed_size) {
      throw McapError(
          offset, "uncompressed chunk holds " + std::to_string(input.size()) +
                      " bytes but claims " + std::to_string(uncompressed_size));
    }
    out->assign(input.begin(), input.end());
    return;
  }
  if (compression == "zstd") {
    const unsigned long long frame =
        ZSTD_getFrameContentSize(input.data(), input.size());
    if (frame == ZSTD_CONTENTSIZE_ERROR) {
      throw McapError(offset, "chunk's zstd data is not a zstd frame");
    }
    if (frame != ZSTD_CONTENTSIZE_UNKNOWN && frame != uncompressed_size) {
      throw McapError(offset, "chunk's zstd frame holds " +
                                  std::to_string(frame) +
                                  " bytes but the chunk claims " +
                                  std::to_string(uncompressed_size));
    }
    out->resize(uncompressed_size);
    const std::size_t n = ZSTD_decompressDCtx(zstd_, out->data(), out->size(),
                                              input.data(), input.size());
    if (ZSTD_isError(n)) {
      throw McapError(offset, std::string("chunk's zstd data is corrupt: ") +
                                  ZSTD_getErrorName(n));
    }
    if (n != uncompressed_size) {
      throw McapError(offset, "chunk decompressed to " + std::to_string(n) +
                                  " bytes but claims " +
                                  std::to_string(uncompressed_size));
    }
    return;
  }
  // lz4 frame format.
  LZ4F_dctx* dctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&dctx, LZ4F_VERSION))) {
    throw McapError("lz4: cannot create a context");
  }
  LZ4F_frameInfo_t info{};
  std::size_t header = input.size();
  const std::size_t got = LZ4F_getFrameInfo(dctx, &info, input.data(), &header);
  if (LZ4F_isError(got)) {
    LZ4F_freeDecompressionContext(dctx);
    throw McapError(offset, std::string("chunk's lz4 data is not an lz4 "
                                        "frame: ") +
                                LZ4F_getErrorName(got));
  }
  if (info.contentSize != 0 && info.contentSize != uncompressed_size) {
    LZ4F_freeDecompressionContext(dctx);
    throw McapError(offset, "chunk's lz4 frame holds " +
                                std::to_string(info.contentSize) +
                                " bytes but the chunk claims " +
                                std::to_string(uncompressed_size));
  }
  out->resize(uncompressed_size);
  std::size_t in_pos = header;
  std::size_t out_pos = 0;
  std::size_t status = 1;
  std::string error;
  while (in_pos < input.size() && status != 0) {
    std::size_t src = input.size() - in_pos;
    std::size_t dst = out->size() - out_pos;
    status = LZ4F_decompress(dctx, out->data() + out_pos, &dst,
                             input.data() + in_pos, &src, nullptr);
    if (LZ4F_isError(status)) {
      error = LZ4F_getErrorName(status);
      break;
    }
    in_pos += src;
    out_pos += dst;
    if (src == 0 && dst == 0) {
      error = "no progress (output larger than claimed)";
      break;
    }
  }
  LZ4F_freeDecompressionContext(dctx);
  if (!error.empty()) {
    throw McapError(offset, "chunk's lz4 data is corrupt: " + error);
  }
  if (status != 0) {
    throw McapError(offset, "chunk's lz4 frame is incomplete");
  }
  if (out_pos != uncompressed_size) {
    throw McapError(offset, "chunk decompressed to " + std::to_string(out_pos) +
                                " bytes but claims " +
                                std::to_string(uncompressed_size));
  }
}

}  // namespace tendril::mcap::internal
