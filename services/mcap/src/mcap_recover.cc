#include "tendril/mcap/mcap_recover.h"

#include <sys/stat.h>

#include <algorithm>
#include <map>

#include "byte_reader.h"
#include "compression.h"
#include "mapped_file.h"
#include "record_parser.h"
#include "tendril/mcap/crc32.h"
#include "tendril/mcap/mcap_error.h"

namespace tendril::mcap {

using internal::ByteReader;
using internal::FrameRecord;
using internal::RecordSpan;

namespace {

bool SameFile(const std::string& a, const std::string& b) {
  struct stat sa {};
  struct stat sb {};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) {
    return false;
  }
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

// Copies records into the writer, renumbering schemas and channels.
class Copier {
 public:
  Copier(McapWriter* writer, RecoverResult* result)
      : writer_(writer), result_(result) {}

  void Schema(const mcap::Schema& s) {
    if (s.id == 0 || schema_ids_.count(s.id) != 0) return;
    schema_ids_[s.id] = writer_->AddSchema(s.name, s.encoding, s.data);
  }
  void Channel(const mcap::Channel& c) {
    if (channel_ids_.count(c.id) != 0) return;
    std::uint16_t schema = 0;
    if (c.schema_id != 0) {
      auto it = schema_ids_.find(c.schema_id);
      if (it == schema_ids_.end()) return;  // schema lost: drop the channel
      schema = it->second;
    }
    channel_ids_[c.id] =
        writer_->AddChannel(schema, c.topic, c.message_encoding, c.metadata);
  }
  void Message(const MessageView& m) {
    auto it = channel_ids_.find(m.channel_id);
    if (it == channel_ids_.end()) return;
    writer_->WriteMessage(it->second, m.sequence, m.log_time, m.publish_time,
                          m.data);
    ++result_->messages;
  }

 private:
  McapWriter* writer_;
  RecoverResult* result_;
  std::map<std::uint16_t, std::uint16_t> schema_ids_;
  std::map<std::uint16_t, std::uint16_t> channel_ids_;
};

// The records of one decompressed chunk, parsed fully before any is copied
// so a chunk is kept whole or not at all.
struct ChunkContent {
  std::vector<mcap::Schema> schemas;
  std::vector<mcap::Channel> channels;
  std::vector<MessageView> messages;
  std::vector<int> order;  // 0 schema, 1 channel, 2 message, in file order
};

ChunkContent ParseChunkContent(std::span<const std::uint8_t> records) {
  ChunkContent out;
  std::uint64_t pos = 0;
  while (pos < records.size()) {
    const RecordSpan rec = FrameRecord(records, pos, 0, "chunk records");
    const std::string name = internal::OpcodeName(rec.opcode);
    ByteReader r(rec.content, rec.offset + 9, name.c_str());
    switch (static_cast<Opcode>(rec.opcode)) {
      case Opcode::kSchema:
        out.schemas.push_back(internal::ParseSchema(r));
        out.order.push_back(0);
        break;
      case Opcode::kChannel:
        out.channels.push_back(internal::ParseChannel(r));
        out.order.push_back(1);
        break;
      case Opcode::kMessage:
        out.messages.push_back(internal::ParseMessage(r));
        out.order.push_back(2);
        break;
      default:
        break;
    }
    pos += rec.total_length();
  }
  return out;
}

}  // namespace

RecoverResult RecoverMcap(const RecoverRequest& request) {
  auto file = internal::MappedFile::Open(request.input);
  if (SameFile(request.input, request.output)) {
    throw McapError("recover: output " + request.output +
                    " is the input file; choose another path");
  }
  const std::span<const std::uint8_t> bytes = file->bytes();
  if (bytes.size() < 8 ||
      !std::equal(std::begin(kMagic), std::end(kMagic), bytes.begin())) {
    throw McapError(0,
                    "not an MCAP file (bad or missing magic); nothing to "
                    "recover");
  }
  const RecordSpan header_rec = FrameRecord(bytes, 8, 0, "the file");
  if (header_rec.opcode != static_cast<std::uint8_t>(Opcode::kHeader)) {
    throw McapError(8, "expected the Header record; nothing to recover");
  }
  const Header header =
      internal::ParseHeader(ByteReader(header_rec.content, 17, "Header"));

  McapWriterOptions options = request.writer;
  if (request.keep_input_profile) options.profile = header.profile;
  RecoverResult result;
  McapWriter writer(request.output, options);
  Copier copier(&writer, &result);
  internal::Decompressor decompressor;
  std::vector<std::uint8_t> buffer;

  std::uint64_t pos = 8 + header_rec.total_length();
  while (true) {
    if (pos == bytes.size()) {
      result.stop_reason = "offset " + std::to_string(pos) +
                           ": file ends without a Data End record";
      break;
    }
    RecordSpan rec;
    try {
      rec = FrameRecord(bytes, pos, 0, "the file");
    } catch (const McapError& e) {
      result.stop_reason = e.what();
      break;
    }
    const auto op = static_cast<Opcode>(rec.opcode);
    if (op == Opcode::kDataEnd || op == Opcode::kFooter) {
      result.input_was_complete = true;
      break;
    }
    const std::string name = internal::OpcodeName(rec.opcode);
    ByteReader r(rec.content, pos + 9, name.c_str());
    try {
      switch (op) {
        case Opcode::kSchema:
          copier.Schema(internal::ParseSchema(r));
          break;
        case Opcode::kChannel:
          copier.Channel(internal::ParseChannel(r));
          break;
        case Opcode::kMessage:
          copier.Message(internal::ParseMessage(r));
          break;
        case Opcode::kMetadata:
          writer.WriteMetadata(internal::ParseMetadata(r));
          ++result.metadata;
          break;
        case Opcode::kChunk: {
          const internal::ChunkRecord c = internal::ParseChunk(r);
          decompressor.Decompress(c.compression, c.records, c.uncompressed_size,
                                  pos, &buffer);
          if (c.uncompressed_crc != 0 &&
              ComputeCrc32(buffer.data(), buffer.size()) !=
                  c.uncompressed_crc) {
            throw McapError(pos, "chunk CRC mismatch");
          }
          const ChunkContent content = ParseChunkContent(buffer);
          std::size_t s = 0, ch = 0, m = 0;
          for (int kind : content.order) {
            if (kind == 0) copier.Schema(content.schemas[s++]);
            if (kind == 1) copier.Channel(content.channels[ch++]);
            if (kind == 2) copier.Message(content.messages[m++]);
          }
          ++result.chunks_recovered;
          break;
        }
        default:
          break;
      }
    } catch (const McapError&) {
      if (writer.failed()) throw;
      if (op == Opcode::kChunk) ++result.chunks_dropped;
    }
    pos += rec.total_length();
  }
  result.valid_bytes = pos;
  writer.Close();
  return result;
}

}  // namespace tendril::mcap
