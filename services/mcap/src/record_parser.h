#pragma once

// Parsers for the content of each MCAP record type (internal to
// tendril_mcap). Each takes a ByteReader over the record's content (after
// opcode and length), reads the fields it knows and ignores any bytes after
// them (records may be extended with new fields). Too-short content throws
// McapError naming the offset.

#include <cstdint>
#include <span>
#include <string>

#include "byte_reader.h"
#include "tendril/mcap/records.h"

namespace tendril::mcap::internal {

/// A Chunk record's fields; `records` points into the file's bytes.
struct ChunkRecord {
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::uint64_t uncompressed_size = 0;
  std::uint32_t uncompressed_crc = 0;
  std::string compression;
  std::span<const std::uint8_t> records;
};

/// The Footer's fields.
struct FooterRecord {
  std::uint64_t summary_start = 0;
  std::uint64_t summary_offset_start = 0;
  std::uint32_t summary_crc = 0;
};

/// One record's framing: opcode, content and where it starts.
struct RecordSpan {
  std::uint8_t opcode = 0;
  std::uint64_t offset = 0;  ///< Offset of the opcode byte.
  std::span<const std::uint8_t> content;
  std::uint64_t total_length() const { return 9 + content.size(); }
};

/// Frames the record at `pos` of `bytes` (whose first byte is at file
/// offset `base`). Throws McapError if the opcode, length or content runs
/// past the end ("truncated ...").
RecordSpan FrameRecord(std::span<const std::uint8_t> bytes, std::uint64_t pos,
                       std::uint64_t base, const char* where);

Header ParseHeader(ByteReader r);
Schema ParseSchema(ByteReader r);
Channel ParseChannel(ByteReader r);
MessageView ParseMessage(ByteReader r);
ChunkRecord ParseChunk(ByteReader r);
Metadata ParseMetadata(ByteReader r);
Statistics ParseStatistics(ByteReader r);
ChunkIndex ParseChunkIndex(ByteReader r);
FooterRecord ParseFooter(ByteReader r);

/// A name for an opcode in error messages ("Chunk", "opcode 0x42").
std::string OpcodeName(std::uint8_t opcode);

}  // namespace tendril::mcap::internal
