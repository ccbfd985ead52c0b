#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "tendril/mcap/records.h"

namespace tendril::mcap {
namespace internal {
class Decompressor;
}  // namespace internal

/// Options of McapReader.
struct McapReaderOptions {
  /// Check every CRC the file carries (chunk, data section, summary,
  /// attachment); a stored CRC of 0 means "none" and is never checked.
  bool validate_crcs = true;
  /// Require the Footer and trailing magic (false accepts a file that ends
  /// cleanly after a complete record, e.g. one still being written).
  bool require_footer = true;
  /// Decompress and validate every chunk in Open (true). False lets Open
  /// index a chunk from the Message Index records that follow it, without
  /// decompressing it, when every channel they name is defined in the data
  /// section or the summary: ForEachMessage then decompresses each chunk
  /// once (instead of Open and ForEachMessage both doing so) and checks it
  /// there, throwing the McapError Open would have thrown (chunk CRC,
  /// corrupt data, bad records, records that disagree with the index),
  /// after visiting the messages that precede the bad chunk. Unknown
  /// compression and every check outside chunks stay in Open; chunks
  /// without Message Index records are still checked in Open.
  bool check_chunks_on_open = true;
  /// ForEachMessage decompresses (and checks) the next chunks on a thread
  /// of its own while the pass visits the current one's messages (two
  /// chunks ahead at most); false does it all on the caller's thread. The
  /// messages, their order and the errors thrown are the same either way.
  bool prefetch_chunks = true;
};

/// Reads an MCAP file (chunked with zstd, lz4 or no compression, or
/// unchunked). Opening scans and validates the whole file: magic, every
/// record's framing, every CRC, chunk sizes, that every channel's schema
/// and every message's channel is defined before use, and the summary and
/// footer. Unknown opcodes are skipped, and records longer than the fields
/// this reader knows are accepted (their extra bytes are ignored). Any
/// problem throws McapError naming the byte offset. Messages are then
/// delivered in log-time order, ties in file order.
class McapReader {
 public:
  /// Memory-maps and validates the file at `path`. Throws McapError.
  static McapReader Open(const std::string& path,
                         McapReaderOptions options = {});
  /// Validates an in-memory file. Throws McapError.
  static McapReader FromBytes(std::vector<std::uint8_t> bytes,
                              McapReaderOptions options = {});

  /// The Header record.
  const Header& header() const { return header_; }
  /// Every schema by id (data section and summary).
  const std::map<std::uint16_t, Schema>& schemas() const { return schemas_; }
  /// Every channel by id (data section and summary).
  const std::map<std::uint16_t, Channel>& channels() const { return channels_; }
  /// Every Metadata record, in file order.
  const std::vector<Metadata>& metadata() const { return metadata_; }
  /// The Statistics record stored in the summary, if any.
  const std::optional<Statistics>& stored_statistics() const {
    return stored_statistics_;
  }
  /// Statistics counted while scanning the data section.
  const Statistics& statistics() const { return statistics_; }
  /// The Chunk Index records stored in the summary, if any.
  const std::vector<ChunkIndex>& chunk_indexes() const {
    return chunk_indexes_;
  }
  /// Whether the file has a summary section.
  bool has_summary() const { return has_summary_; }
  /// How many chunks Open indexed without decompressing them (only with
  /// check_chunks_on_open false); ForEachMessage checks those.
  std::size_t deferred_chunk_count() const;
  /// File size in bytes.
  std::uint64_t file_size() const { return bytes_.size(); }

  /// Calls `visit` for every message in log-time order (ties in file
  /// order); the view's data is valid only during the call. Decompresses
  /// each chunk once per call unless chunks overlap in log time by more
  /// than a few chunks. Throws McapError if the underlying file changed
  /// since Open, or for a chunk Open deferred (check_chunks_on_open false)
  /// that is bad.
  void ForEachMessage(
      const std::function<void(const MessageView&)>& visit) const;

 private:
  McapReader() = default;
  void Scan();
  void ScanChunk(std::uint64_t chunk_offset, std::uint32_t chunk_number,
                 std::span<const std::uint8_t> records);
  void AddSchema(const Schema& s, std::uint64_t offset);
  void AddChannel(const Channel& c, std::uint64_t offset);
  void ScanSummary(std::uint64_t pos, std::uint64_t data_end_offset);
  void FinishPendingChunk();
  // Scans again with check_chunks_on_open (keeping the options).
  void RescanEagerly();
  bool DeferredChunksUsable() const;

  struct MessageRef {
    std::uint64_t log_time = 0;
    std::uint32_t chunk = 0;   // kNoChunk: a data-section message
    std::uint64_t offset = 0;  // record offset (in chunk or file)
    std::uint16_t channel_id = 0;
  };
  struct ChunkRef {
    std::uint64_t offset = 0;  // file offset of the Chunk record
    std::string compression;
    std::span<const std::uint8_t> compressed;
    std::uint64_t uncompressed_size = 0;
    std::uint32_t uncompressed_crc = 0;
    // Checked by ForEachMessage: Open indexed it from `indexed` (its Message
    // Index entries, sorted by offset) without decompressing it.
    bool deferred = false;
    bool index_unusable = false;  // a Message Index record failed to parse
    std::vector<MessageRef> indexed;
  };
  // Decompresses chunk `number` into `out`; a deferred chunk is checked.
  void LoadChunk(internal::Decompressor* decompressor, std::uint32_t number,
                 std::vector<std::uint8_t>* out) const;
  void CheckDeferredChunk(const ChunkRef& c,
                          std::span<const std::uint8_t> records) const;
  static constexpr std::uint32_t kNoChunk = 0xFFFFFFFFu;

  McapReaderOptions options_;
  std::shared_ptr<const void> owner_;
  std::span<const std::uint8_t> bytes_;
  Header header_;
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::vector<Metadata> metadata_;
  std::optional<Statistics> stored_statistics_;
  Statistics statistics_;
  std::vector<ChunkIndex> chunk_indexes_;
  bool has_summary_ = false;
  std::vector<ChunkRef> chunks_;
  std::vector<MessageRef> messages_;  // sorted by log time, stable
  // Open's scan: the chunk whose Message Index records are being read.
  std::optional<std::uint32_t> pending_chunk_;
  std::span<const std::uint8_t> pending_records_;
};

}  // namespace tendril::mcap
