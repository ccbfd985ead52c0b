#include "tendril/mcap/mcap_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include "byte_writer.h"
#include "compression.h"
#include "tendril/mcap/mcap_error.h"

namespace tendril::mcap {

using internal::ByteWriter;

namespace {

constexpr std::uint8_t Op(Opcode op) { return static_cast<std::uint8_t>(op); }

}  // namespace

McapWriter::McapWriter(const std::string& path, McapWriterOptions options)
    : options_(std::move(options)), path_(path) {
  if (!internal::IsKnownCompression(options_.compression)) {
    throw McapError("unknown compression '" + options_.compression +
                    "' (known: zstd, lz4, none)");
  }
  if (options_.chunk_size == 0) throw McapError("chunk_size must be > 0");
  compressor_ = std::make_unique<internal::Compressor>(options_.zstd_level);
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw McapError("cannot create " + path + ": " + std::strerror(errno));
  }
  out_.assign(std::begin(kMagic), std::end(kMagic));
  ByteWriter w(&out_);
  const std::size_t at = w.BeginRecord(Op(Opcode::kHeader));
  w.String(options_.profile);
  w.String(options_.library);
  w.EndRecord(at);
  try {
    data_crc_.Update(out_);
    WriteOut(out_);
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }
}

McapWriter::~McapWriter() {
  try {
    Close();
  } catch (...) {
    // The file stays recoverable up to its last complete chunk.
  }
  if (fd_ >= 0) ::close(fd_);
}

void McapWriter::CheckUsable() const {
  if (failed_) {
    throw McapError("MCAP writer for " + path_ +
                    " failed on an earlier write; the file is valid up to "
                    "its last complete chunk (tendril-cli mcap recover)");
  }
  if (closed_) throw McapError("MCAP writer for " + path_ + " is closed");
}

void McapWriter::WriteOut(const std::vector<std::uint8_t>& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      failed_ = true;
      throw McapError("writing " + path_ + " at byte " +
                      std::to_string(offset_ + done) + ": " +
                      std::strerror(errno));
    }
    done += static_cast<std::size_t>(n);
  }
  offset_ += bytes.size();
  stats_.file_bytes = offset_;
}

std::uint16_t McapWriter::AddSchema(const std::string& name,
                                    const std::string& encoding,
                                    std::span<const std::uint8_t> data) {
  CheckUsable();
  if (schemas_.size() >= 0xFFFF) throw McapError("too many schemas (65535)");
  Schema s;
  s.id = static_cast<std::uint16_t>(schemas_.size() + 1);
  s.name = name;
  s.encoding = encoding;
  s.data.assign(data.begin(), data.end());
  std::vector<std::uint8_t> rec;
  ByteWriter w(&rec);
  const std::size_t at = w.BeginRecord(Op(Opcode::kSchema));
  w.U16(s.id);
  w.String(s.name);
  w.String(s.encoding);
  w.U32(static_cast<std::uint32_t>(s.data.size()));
  w.Bytes(s.data);
  w.EndRecord(at);
  AppendToData(rec);
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

std::uint16_t McapWriter::AddSchema(const std::string& name,
                                    const std::string& encoding,
                                    const std::string& data) {
  return AddSchema(
      name, encoding,
      std::span<const std::uint8_t>(
          reinterpret_cast<const std::uint8_t*>(data.data()), data.size()));
}

std::uint16_t McapWriter::AddChannel(
    std::uint16_t schema_id, const std::string& topic,
    const std::string& message_encoding,
    const std::map<std::string, std::string>& metadata) {
  CheckUsable();
  if (schema_id > schemas_.size()) {
    throw McapError("channel " + topic + ": schema id " +
                    std::to_string(schema_id) + " was never added");
  }
  if (channels_.size() > 0xFFFF) throw McapError("too many channels (65536)");
  Channel c;
  c.id = static_cast<std::uint16_t>(channels_.size());
  c.schema_id = schema_id;
  c.topic = topic;
  c.message_encoding = message_encoding;
  c.metadata = metadata;
  std::vector<std::uint8_t> rec;
  ByteWriter w(&rec);
  const std::size_t at = w.BeginRecord(Op(Opcode::kChannel));
  w.U16(c.id);
  w.U16(c.schema_id);
  w.String(c.topic);
  w.String(c.message_encoding);
  w.StringMap(c.metadata);
  w.EndRecord(at);
  AppendToData(rec);
  channels_.push_back(std::move(c));
  return channels_.back().id;
}

void McapWriter::AppendToData(std::span<const std::uint8_t> record) {
  chunk_.insert(chunk_.end(), record.begin(), record.end());
  if (chunk_.size() >= options_.chunk_size) Flush();
}

void McapWriter::WriteMessage(std::uint16_t channel_id, std::uint32_t sequence,
                              std::uint64_t log_time,
                              std::uint64_t publish_time,
                              std::span<const std::uint8_t> data) {
  CheckUsable();
  if (channel_id >= channels_.size()) {
    throw McapError("message on channel " + std::to_string(channel_id) +
                    ", which was never added");
  }
  const std::uint64_t offset_in_chunk = chunk_.size();
  ByteWriter w(&chunk_);
  w.U8(Op(Opcode::kMessage));
  w.U64(2 + 4 + 8 + 8 + data.size());
  w.U16(channel_id);
  w.U32(sequence);
  w.U64(log_time);
  w.U64(publish_time);
  w.Bytes(data);
  if (options_.use_chunks) {
    chunk_index_entries_[channel_id].emplace_back(log_time, offset_in_chunk);
    if (!chunk_has_messages_ || log_time < chunk_start_time_) {
      chunk_start_time_ = log_time;
    }
    if (!chunk_has_messages_ || log_time > chunk_end_time_) {
      chunk_end_time_ = log_time;
    }
    chunk_has_messages_ = true;
  }
  if (statistics_.message_count == 0 ||
      log_time < statistics_.message_start_time) {
    statistics_.message_start_time = log_time;
  }
  if (statistics_.message_count == 0 ||
      log_time > statistics_.message_end_time) {
    statistics_.message_end_time = log_time;
  }
  ++statistics_.message_count;
  ++statistics_.channel_message_counts[channel_id];
  ++stats_.messages;
  stats_.payload_bytes += data.size();
  if (chunk_.size() >= options_.chunk_size) Flush();
}

void McapWriter::FinishChunk() {
  const std::uint32_t crc = ComputeCrc32(chunk_.data(), chunk_.size());
  const std::uint64_t chunk_start = offset_;
  out_.clear();
  ByteWriter w(&out_);
  const std::size_t at = w.BeginRecord(Op(Opcode::kChunk));
  w.U64(chunk_start_time_);
  w.U64(chunk_end_time_);
  w.U64(chunk_.size());
  w.U32(crc);
  w.String(options_.compression);
  const std::size_t records_len_at = w.size();
  w.U64(0);
  compressor_->Compress(options_.compression, chunk_, &out_);
  const std::uint64_t compressed = out_.size() - records_len_at - 8;
  w.PutU64At(records_len_at, compressed);
  w.EndRecord(at);

  ChunkIndex index;
  index.message_start_time = chunk_start_time_;
  index.message_end_time = chunk_end_time_;
  index.chunk_start_offset = chunk_start;
  index.chunk_length = out_.size();
  index.compression = options_.compression;
  index.compressed_size = compressed;
  index.uncompressed_size = chunk_.size();
  for (const auto& [channel, entries] : chunk_index_entries_) {
    index.message_index_offsets[channel] = chunk_start + out_.size();
    const std::size_t mat = w.BeginRecord(Op(Opcode::kMessageIndex));
    w.U16(channel);
    w.U32(static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [time, off] : entries) {
      w.U64(time);
      w.U64(off);
    }
    w.EndRecord(mat);
  }
  index.message_index_length = out_.size() - index.chunk_length;

  data_crc_.Update(out_);
  WriteOut(out_);
  if (options_.sync_each_chunk && ::fdatasync(fd_) != 0) {
    failed_ = true;
    throw McapError("syncing " + path_ + ": " + std::strerror(errno));
  }
  chunk_indexes_.push_back(std::move(index));
  ++statistics_.chunk_count;
  ++stats_.chunks;
  chunk_.clear();
  chunk_index_entries_.clear();
  chunk_has_messages_ = false;
  chunk_start_time_ = 0;
  chunk_end_time_ = 0;
}

void McapWriter::Flush() {
  CheckUsable();
  if (chunk_.empty()) return;
  if (options_.use_chunks) {
    FinishChunk();
  } else {
    data_crc_.Update(chunk_);
    WriteOut(chunk_);
    chunk_.clear();
  }
}

void McapWriter::WriteMetadata(const Metadata& metadata) {
  CheckUsable();
  Flush();
  out_.clear();
  ByteWriter w(&out_);
  const std::size_t at = w.BeginRecord(Op(Opcode::kMetadata));
  w.String(metadata.name);
  w.StringMap(metadata.metadata);
  w.EndRecord(at);
  const std::uint64_t offset = offset_;
  data_crc_.Update(out_);
  WriteOut(out_);
  metadata_indexes_.push_back({offset, out_.size(), metadata.name});
  ++statistics_.metadata_count;
}

void McapWriter::Close() {
  if (closed_) return;
  if (failed_) {
    closed_ = true;
    ::close(fd_);
    fd_ = -1;
    CheckUsable();  // throws the "failed earlier" error
  }
  Flush();
  WriteSummaryAndFooter();
  closed_ = true;
  if (options_.sync_each_chunk && ::fdatasync(fd_) != 0) {
    failed_ = true;
    throw McapError("syncing " + path_ + ": " + std::strerror(errno));
  }
  if (::close(fd_) != 0) {
    fd_ = -1;
    failed_ = true;
    throw McapError("closing " + path_ + ": " + std::strerror(errno));
  }
  fd_ = -1;
}

void McapWriter::WriteSummaryAndFooter() {
  out_.clear();
  ByteWriter w(&out_);
  {
    const std::size_t at = w.BeginRecord(Op(Opcode::kDataEnd));
    w.U32(data_crc_.Value());
    w.EndRecord(at);
  }
  const std::size_t summary_begin = out_.size();
  const std::uint64_t summary_start = offset_ + summary_begin;
  std::vector<SummaryOffset> groups;
  auto begin_group = [&](Opcode op) {
    groups.push_back({Op(op), offset_ + out_.size(), 0});
  };
  auto end_group = [&]() {
    groups.back().group_length =
        offset_ + out_.size() - groups.back().group_start;
  };

  if (!schemas_.empty()) {
    begin_group(Opcode::kSchema);
    for (const Schema& s : schemas_) {
      const std::size_t at = w.BeginRecord(Op(Opcode::kSchema));
      w.U16(s.id);
      w.String(s.name);
      w.String(s.encoding);
      w.U32(static_cast<std::uint32_t>(s.data.size()));
      w.Bytes(s.data);
      w.EndRecord(at);
    }
    end_group();
  }
  if (!channels_.empty()) {
    begin_group(Opcode::kChannel);
    for (const Channel& c : channels_) {
      const std::size_t at = w.BeginRecord(Op(Opcode::kChannel));
      w.U16(c.id);
      w.U16(c.schema_id);
      w.String(c.topic);
      w.String(c.message_encoding);
      w.StringMap(c.metadata);
      w.EndRecord(at);
    }
    end_group();
  }
  statistics_.schema_count = static_cast<std::uint16_t>(schemas_.size());
  statistics_.channel_count = static_cast<std::uint32_t>(channels_.size());
  for (const Channel& c : channels_) statistics_.channel_message_counts[c.id];
  begin_group(Opcode::kStatistics);
  {
    const Statistics& s = statistics_;
    const std::size_t at = w.BeginRecord(Op(Opcode::kStatistics));
    w.U64(s.message_count);
    w.U16(s.schema_count);
    w.U32(s.channel_count);
    w.U32(s.attachment_count);
    w.U32(s.metadata_count);
    w.U32(s.chunk_count);
    w.U64(s.message_start_time);
    w.U64(s.message_end_time);
    w.U16U64Map(s.channel_message_counts);
    w.EndRecord(at);
  }
  end_group();
  if (!chunk_indexes_.empty()) {
    begin_group(Opcode::kChunkIndex);
    for (const ChunkIndex& c : chunk_indexes_) {
      const std::size_t at = w.BeginRecord(Op(Opcode::kChunkIndex));
      w.U64(c.message_start_time);
      w.U64(c.message_end_time);
      w.U64(c.chunk_start_offset);
      w.U64(c.chunk_length);
      w.U16U64Map(c.message_index_offsets);
      w.U64(c.message_index_length);
      w.String(c.compression);
      w.U64(c.compressed_size);
      w.U64(c.uncompressed_size);
      w.EndRecord(at);
    }
    end_group();
  }
  if (!metadata_indexes_.empty()) {
    begin_group(Opcode::kMetadataIndex);
    for (const MetadataIndex& m : metadata_indexes_) {
      const std::size_t at = w.BeginRecord(Op(Opcode::kMetadataIndex));
      w.U64(m.offset);
      w.U64(m.length);
      w.String(m.name);
      w.EndRecord(at);
    }
    end_group();
  }
  const std::uint64_t summary_offset_start = offset_ + out_.size();
  for (const SummaryOffset& g : groups) {
    const std::size_t at = w.BeginRecord(Op(Opcode::kSummaryOffset));
    w.U8(g.group_opcode);
    w.U64(g.group_start);
    w.U64(g.group_length);
    w.EndRecord(at);
  }
  // The footer's length is written directly: the summary CRC covers it.
  w.U8(Op(Opcode::kFooter));
  w.U64(8 + 8 + 4);
  w.U64(summary_start);
  w.U64(summary_offset_start);
  w.U32(ComputeCrc32(out_.data() + summary_begin, out_.size() - summary_begin));
  w.Bytes(kMagic, sizeof(kMagic));
  WriteOut(out_);
}

}  // namespace tendril::mcap
