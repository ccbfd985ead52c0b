#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "tendril/mcap/crc32.h"
#include "tendril/mcap/records.h"

namespace tendril::mcap {

namespace internal {
class Compressor;
}

/// Options of McapWriter; the defaults write what the `ros2` profile and
/// indexed readers expect.
struct McapWriterOptions {
  /// Header profile ("ros2" for ROS 2 CDR recordings).
  std::string profile = "ros2";
  /// Header library string.
  std::string library = "tendril_mcap";
  /// Chunk compression: "zstd", "lz4" or "" (none).
  std::string compression = "zstd";
  /// zstd level used when compression is "zstd".
  int zstd_level = 1;
  /// A chunk is closed once its uncompressed records reach this size.
  std::uint64_t chunk_size = 4 << 20;
  /// false writes Schema, Channel and Message records directly in the data
  /// section (no chunks, no message or chunk indexes).
  bool use_chunks = true;
  /// fdatasync the file after each chunk (survives power loss, slower).
  /// Without it each chunk is still handed to the kernel when it closes,
  /// so a crashed process loses at most the open chunk.
  bool sync_each_chunk = false;
};

/// Counts of what McapWriter has written so far.
struct McapWriterStats {
  std::uint64_t messages = 0;
  std::uint64_t payload_bytes = 0;  ///< Sum of message data sizes.
  std::uint64_t chunks = 0;
  std::uint64_t file_bytes = 0;  ///< Bytes written to the file so far.
};

/// Writes an MCAP file: header, Schema/Channel/Message records in
/// compressed chunks with per-chunk Message Index records, Metadata, and at
/// Close() the Data End (with the data section CRC), a summary (Schema and
/// Channel copies, Statistics, Chunk and Metadata Indexes), Summary Offset
/// records and the Footer (with the summary CRC). Every finished chunk is
/// written to the file at once, so a file cut anywhere holds every earlier
/// chunk intact (see RecoverMcap). Any failed write throws McapError with
/// the system's reason (e.g. "No space left on device") and leaves the
/// writer failed: later calls throw, and the file is valid up to the last
/// complete chunk. Not thread-safe.
class McapWriter {
 public:
  /// Creates (truncates) `path` and writes the magic and Header. Throws
  /// McapError if the file cannot be created or written.
  McapWriter(const std::string& path, McapWriterOptions options = {});
  /// Closes the file properly if Close() was not called; never throws
  /// (a failure then leaves a recoverable file).
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// Adds a schema; returns its id (1, 2, ...). The Schema record goes
  /// into the data section before any channel that uses it.
  std::uint16_t AddSchema(const std::string& name, const std::string& encoding,
                          std::span<const std::uint8_t> data);
  /// Adds a schema whose data is text.
  std::uint16_t AddSchema(const std::string& name, const std::string& encoding,
                          const std::string& data);
  /// Adds a channel; returns its id (0, 1, ...). Throws McapError if
  /// schema_id is neither 0 nor a schema added before.
  std::uint16_t AddChannel(std::uint16_t schema_id, const std::string& topic,
                           const std::string& message_encoding,
                           const std::map<std::string, std::string>& metadata);
  /// Writes one message on a channel added before (else McapError).
  void WriteMessage(std::uint16_t channel_id, std::uint32_t sequence,
                    std::uint64_t log_time, std::uint64_t publish_time,
                    std::span<const std::uint8_t> data);
  /// Writes a Metadata record (closing the open chunk first).
  void WriteMetadata(const Metadata& metadata);
  /// Closes the open chunk and hands it to the kernel now.
  void Flush();
  /// Finishes the file (data end, summary, footer, magic) and closes it.
  /// Idempotent; throws McapError if a write fails.
  void Close();

  /// What has been written so far.
  const McapWriterStats& stats() const { return stats_; }
  /// Bytes of records not yet handed to the file (the open chunk,
  /// uncompressed): stats().file_bytes plus these bound the file's size
  /// before Close() adds the summary.
  std::uint64_t pending_bytes() const { return chunk_.size(); }
  /// Whether a write has failed (the writer then refuses further calls).
  bool failed() const { return failed_; }

 private:
  void CheckUsable() const;
  void AppendToData(std::span<const std::uint8_t> record);
  void FinishChunk();
  void WriteOut(const std::vector<std::uint8_t>& bytes);
  void WriteSummaryAndFooter();

  McapWriterOptions options_;
  int fd_ = -1;
  std::string path_;
  bool failed_ = false;
  bool closed_ = false;
  std::unique_ptr<internal::Compressor> compressor_;

  std::uint64_t offset_ = 0;  // Bytes written to the file.
  Crc32 data_crc_;            // Over every byte written before Data End.

  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;

  // The open chunk (or, unchunked, bytes waiting to be written).
  std::vector<std::uint8_t> chunk_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>>
      chunk_index_entries_;  // channel -> (log_time, offset in chunk)
  std::uint64_t chunk_start_time_ = 0;
  std::uint64_t chunk_end_time_ = 0;
  bool chunk_has_messages_ = false;

  std::vector<std::uint8_t> out_;  // Scratch for records being written.

  std::vector<ChunkIndex> chunk_indexes_;
  struct MetadataIndex {
    std::uint64_t offset;
    std::uint64_t length;
    std::string name;
  };
  std::vector<MetadataIndex> metadata_indexes_;
  Statistics statistics_;
  McapWriterStats stats_;
};

}  // namespace tendril::mcap
