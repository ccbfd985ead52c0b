#include "record_parser.h"

#include <cstdio>

#include "tendril/mcap/mcap_error.h"

namespace tendril::mcap::internal {

std::string OpcodeName(std::uint8_t opcode) {
  switch (static_cast<Opcode>(opcode)) {
    case Opcode::kHeader:
      return "Header";
    case Opcode::kFooter:
      return "Footer";
    case Opcode::kSchema:
      return "Schema";
    case Opcode::kChannel:
      return "Channel";
    case Opcode::kMessage:
      return "Message";
    case Opcode::kChunk:
      return "Chunk";
    case Opcode::kMessageIndex:
      return "Message Index";
    case Opcode::kChunkIndex:
      return "Chunk Index";
    case Opcode::kAttachment:
      return "Attachment";
    case Opcode::kAttachmentIndex:
      return "Attachment Index";
    case Opcode::kStatistics:
      return "Statistics";
    case Opcode::kMetadata:
      return "Metadata";
    case Opcode::kMetadataIndex:
      return "Metadata Index";
    case Opcode::kSummaryOffset:
      return "Summary Offset";
    case Opcode::kDataEnd:
      return "Data End";
  }
  char buf[24];
  std::snprintf(buf, sizeof(buf), "opcode 0x%02X", opcode);
  return buf;
}

RecordSpan FrameRecord(std::span<const std::uint8_t> bytes, std::uint64_t pos,
                       std::uint64_t base, const char* where) {
  const std::uint64_t left = bytes.size() - pos;
  if (left < 9) {
    throw McapError(base + pos,
                    std::string("truncated: ") + where + " ends after " +
                        std::to_string(left) +
                        " bytes of a record's 9-byte opcode and length");
  }
  RecordSpan rec;
  rec.opcode = bytes[pos];
  rec.offset = base + pos;
  std::uint64_t length = 0;
  for (int i = 0; i < 8; ++i)
    length |= std::uint64_t{bytes[pos + 1 + i]} << (8 * i);
  if (length > left - 9) {
    throw McapError(base + pos, "truncated: " + OpcodeName(rec.opcode) +
                                    " record claims " + std::to_string(length) +
                                    " bytes but " + where + " has only " +
                                    std::to_string(left - 9) + " left");
  }
  rec.content = bytes.subspan(pos + 9, length);
  return rec;
}

Header ParseHeader(ByteReader r) {
  Header h;
  h.profile = r.String("profile");
  h.library = r.String("library");
  return h;
}

Schema ParseSchema(ByteReader r) {
  Schema s;
  s.id = r.U16();
  s.name = r.String("name");
  s.encoding = r.String("encoding");
  const std::uint32_t n = r.U32();
  auto data = r.Bytes(n, "data");
  s.data.assign(data.begin(), data.end());
  return s;
}

Channel ParseChannel(ByteReader r) {
  Channel c;
  c.id = r.U16();
  c.schema_id = r.U16();
  c.topic = r.String("topic");
  c.message_encoding = r.String("message_encoding");
  c.metadata = r.StringMap("metadata");
  return c;
}

MessageView ParseMessage(ByteReader r) {
  MessageView m;
  m.channel_id = r.U16();
  m.sequence = r.U32();
  m.log_time = r.U64();
  m.publish_time = r.U64();
  m.data = r.Rest();
  return m;
}

ChunkRecord ParseChunk(ByteReader r) {
  ChunkRecord c;
  c.message_start_time = r.U64();
  c.message_end_time = r.U64();
  c.uncompressed_size = r.U64();
  c.uncompressed_crc = r.U32();
  c.compression = r.String("compression");
  const std::uint64_t n = r.U64();
  c.records = r.Bytes(n, "records");
  return c;
}

Metadata ParseMetadata(ByteReader r) {
  Metadata m;
  m.name = r.String("name");
  m.metadata = r.StringMap("metadata");
  return m;
}

Statistics ParseStatistics(ByteReader r) {
  Statistics s;
  s.message_count = r.U64();
  s.schema_count = r.U16();
  s.channel_count = r.U32();
  s.attachment_count = r.U32();
  s.metadata_count = r.U32();
  s.chunk_count = r.U32();
  s.message_start_time = r.U64();
  s.message_end_time = r.U64();
  s.channel_message_counts = r.U16U64Map("channel_message_counts");
  return s;
}

ChunkIndex ParseChunkIndex(ByteReader r) {
  ChunkIndex c;
  c.message_start_time = r.U64();
  c.message_end_time = r.U64();
  c.chunk_start_offset = r.U64();
  c.chunk_length = r.U64();
  c.message_index_offsets = r.U16U64Map("message_index_offsets");
  c.message_index_length = r.U64();
  c.compression = r.String("compression");
  c.compressed_size = r.U64();
  c.uncompressed_size = r.U64();
  return c;
}

FooterRecord ParseFooter(ByteReader r) {
  FooterRecord f;
  f.summary_start = r.U64();
  f.summary_offset_start = r.U64();
  f.summary_crc = r.U32();
  return f;
}

}  // namespace tendril::mcap::internal
