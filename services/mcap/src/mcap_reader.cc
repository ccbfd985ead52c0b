#include "tendril/mcap/mcap_reader.h"

#include <algorithm>
#include <cerrno>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <exception>
#include <mutex>
#include <set>
#include <thread>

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

std::string Hex(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "0x%08X", v);
  return buf;
}

}  // namespace

McapReader McapReader::Open(const std::string& path,
                            McapReaderOptions options) {
  auto file = internal::MappedFile::Open(path);
  McapReader reader;
  reader.options_ = options;
  reader.bytes_ = file->bytes();
  reader.owner_ = file;
  reader.Scan();
  return reader;
}

McapReader McapReader::FromBytes(std::vector<std::uint8_t> bytes,
                                 McapReaderOptions options) {
  auto owned = std::make_shared<std::vector<std::uint8_t>>(std::move(bytes));
  McapReader reader;
  reader.options_ = options;
  reader.bytes_ = std::span<const std::uint8_t>(owned->data(), owned->size());
  reader.owner_ = owned;
  reader.Scan();
  return reader;
}

namespace {

// The error for a schema or channel id defined again with other content.
McapError RedefinedError(std::uint64_t offset, const char* kind,
                         std::uint64_t id, const std::string& name,
                         const std::string& first_name) {
  return McapError(offset, std::string(kind) + " " + std::to_string(id) +
                               " redefined differently ('" + name +
                               "' after '" + first_name + "')");
}

}  // namespace

void McapReader::AddSchema(const Schema& s, std::uint64_t offset) {
  if (s.id == 0) return;  // invalid per the specification; ignored
  auto [it, inserted] = schemas_.emplace(s.id, s);
  if (!inserted && !(it->second == s)) {
    throw RedefinedError(offset, "schema", s.id, s.name, it->second.name);
  }
}

void McapReader::AddChannel(const Channel& c, std::uint64_t offset) {
  if (c.schema_id != 0 && schemas_.count(c.schema_id) == 0) {
    throw McapError(offset, "channel " + std::to_string(c.id) + " (" + c.topic +
                                ") refers to schema " +
                                std::to_string(c.schema_id) +
                                ", which is not defined before it");
  }
  auto [it, inserted] = channels_.emplace(c.id, c);
  if (!inserted && !(it->second == c)) {
    throw RedefinedError(offset, "channel", c.id, c.topic, it->second.topic);
  }
}

void McapReader::ScanChunk(std::uint64_t chunk_offset,
                           std::uint32_t chunk_number,
                           std::span<const std::uint8_t> records) {
  std::uint64_t pos = 0;
  try {
    while (pos < records.size()) {
      const RecordSpan rec = FrameRecord(records, pos, 0, "chunk records");
      const std::string name = internal::OpcodeName(rec.opcode);
      ByteReader r(rec.content, rec.offset + 9, name.c_str());
      switch (static_cast<Opcode>(rec.opcode)) {
        case Opcode::kSchema:
          AddSchema(internal::ParseSchema(r), rec.offset);
          break;
        case Opcode::kChannel:
          AddChannel(internal::ParseChannel(r), rec.offset);
          break;
        case Opcode::kMessage: {
          const MessageView m = internal::ParseMessage(r);
          if (channels_.count(m.channel_id) == 0) {
            throw McapError(rec.offset, "message on channel " +
                                            std::to_string(m.channel_id) +
                                            ", which is not defined before it");
          }
          messages_.push_back(
              {m.log_time, chunk_number, rec.offset, m.channel_id});
          break;
        }
        default:
          break;  // Other and unknown records inside chunks are skipped.
      }
      pos += rec.total_length();
    }
  } catch (const McapError& e) {
    throw McapError(
        chunk_offset,
        std::string("in the chunk's decompressed records, ") + e.what());
  }
}

void McapReader::FinishPendingChunk() {
  if (!pending_chunk_) return;
  ChunkRef& c = chunks_[*pending_chunk_];
  pending_chunk_.reset();
  c.deferred = !c.index_unusable;
  std::sort(c.indexed.begin(), c.indexed.end(),
            [](const MessageRef& a, const MessageRef& b) {
              return a.offset < b.offset;
            });
  // In file order, as the eager scan would have listed them.
  messages_.insert(messages_.end(), c.indexed.begin(), c.indexed.end());
}

bool McapReader::DeferredChunksUsable() const {
  std::map<std::uint64_t, const ChunkIndex*> by_offset;
  for (const ChunkIndex& ci : chunk_indexes_) {
    by_offset[ci.chunk_start_offset] = &ci;
  }
  for (const ChunkRef& c : chunks_) {
    if (!c.deferred) return false;
    if (c.indexed.empty()) {
      // No Message Index record: usable only if the summary says the chunk
      // holds no message.
      auto it = by_offset.find(c.offset);
      if (it == by_offset.end() || !it->second->message_index_offsets.empty()) {
        return false;
      }
    }
    for (std::size_t i = 0; i < c.indexed.size(); ++i) {
      const MessageRef& m = c.indexed[i];
      // Each entry must name a known channel and a distinct offset inside
      // the chunk (room for at least a record's opcode and length).
      if (channels_.count(m.channel_id) == 0 ||
          m.offset >= c.uncompressed_size ||
          c.uncompressed_size - m.offset < 9 ||
          (i > 0 && c.indexed[i - 1].offset == m.offset)) {
        return false;
      }
    }
  }
  return true;
}

std::size_t McapReader::deferred_chunk_count() const {
  return static_cast<std::size_t>(
      std::count_if(chunks_.begin(), chunks_.end(),
                    [](const ChunkRef& c) { return c.deferred; }));
}

void McapReader::CheckDeferredChunk(
    const ChunkRef& c, std::span<const std::uint8_t> records) const {
  std::size_t seen = 0;
  std::uint64_t pos = 0;
  try {
    while (pos < records.size()) {
      const RecordSpan rec = FrameRecord(records, pos, 0, "chunk records");
      const std::string name = internal::OpcodeName(rec.opcode);
      ByteReader r(rec.content, rec.offset + 9, name.c_str());
      switch (static_cast<Opcode>(rec.opcode)) {
        case Opcode::kSchema: {
          const Schema s = internal::ParseSchema(r);
          if (s.id == 0) break;
          auto it = schemas_.find(s.id);
          if (it == schemas_.end()) {
            throw McapError(rec.offset,
                            "schema " + std::to_string(s.id) + " ('" + s.name +
                                "') is in a chunk Open did not read and not "
                                "in the summary");
          }
          if (!(it->second == s)) {
            throw RedefinedError(rec.offset, "schema", s.id, s.name,
                                 it->second.name);
          }
          break;
        }
        case Opcode::kChannel: {
          const Channel ch = internal::ParseChannel(r);
          auto it = channels_.find(ch.id);
          if (it == channels_.end()) {
            throw McapError(rec.offset,
                            "channel " + std::to_string(ch.id) + " (" +
                                ch.topic +
                                ") is in a chunk Open did not read and not "
                                "in the summary");
          }
          if (!(it->second == ch)) {
            throw RedefinedError(rec.offset, "channel", ch.id, ch.topic,
                                 it->second.topic);
          }
          break;
        }
        case Opcode::kMessage: {
          const MessageView m = internal::ParseMessage(r);
          auto it =
              std::lower_bound(c.indexed.begin(), c.indexed.end(), rec.offset,
                               [](const MessageRef& e, std::uint64_t off) {
                                 return e.offset < off;
                               });
          if (it == c.indexed.end() || it->offset != rec.offset ||
              it->log_time != m.log_time || it->channel_id != m.channel_id) {
            throw McapError(rec.offset,
                            "message on channel " +
                                std::to_string(m.channel_id) + " at log time " +
                                std::to_string(m.log_time) +
                                " is not listed so by the chunk's Message "
                                "Index records");
          }
          ++seen;
          break;
        }
        default:
          break;  // Other and unknown records inside chunks are skipped.
      }
      pos += rec.total_length();
    }
  } catch (const McapError& e) {
    throw McapError(
        c.offset,
        std::string("in the chunk's decompressed records, ") + e.what());
  }
  if (seen != c.indexed.size()) {
    throw McapError(c.offset, "the chunk's Message Index records list " +
                                  std::to_string(c.indexed.size()) +
                                  " messages, but it holds " +
                                  std::to_string(seen));
  }
}

void McapReader::LoadChunk(internal::Decompressor* decompressor,
                           std::uint32_t number,
                           std::vector<std::uint8_t>* out) const {
  const ChunkRef& c = chunks_[number];
  decompressor->Decompress(c.compression, c.compressed, c.uncompressed_size,
                           c.offset, out);
  if (!c.deferred) return;
  if (options_.validate_crcs && c.uncompressed_crc != 0) {
    const std::uint32_t computed = ComputeCrc32(out->data(), out->size());
    if (computed != c.uncompressed_crc) {
      throw McapError(c.offset, "chunk CRC mismatch (chunk says " +
                                    Hex(c.uncompressed_crc) +
                                    ", decompressed records give " +
                                    Hex(computed) + ")");
    }
  }
  CheckDeferredChunk(c, *out);
}

void McapReader::RescanEagerly() {
  McapReader eager;
  eager.options_ = options_;
  eager.options_.check_chunks_on_open = true;
  eager.bytes_ = bytes_;
  eager.owner_ = owner_;
  eager.Scan();
  eager.options_ = options_;
  *this = std::move(eager);
}

void McapReader::Scan() {
  const std::uint64_t size = bytes_.size();
  if (size < 8 ||
      !std::equal(std::begin(kMagic), std::end(kMagic), bytes_.begin())) {
    throw McapError(0, size < 8 ? "truncated: shorter than the MCAP magic"
                                : "not an MCAP file (bad magic)");
  }
  std::uint64_t pos = 8;
  {
    const RecordSpan rec = FrameRecord(bytes_, pos, 0, "the file");
    if (rec.opcode != static_cast<std::uint8_t>(Opcode::kHeader)) {
      throw McapError(pos, "expected the Header record, found " +
                               internal::OpcodeName(rec.opcode));
    }
    header_ = internal::ParseHeader(ByteReader(rec.content, pos + 9, "Header"));
    pos += rec.total_length();
  }
  internal::Decompressor decompressor;
  std::vector<std::uint8_t> buffer;
  std::set<std::uint64_t> chunk_offsets;
  while (true) {
    if (pos == size) {
      FinishPendingChunk();
      if (!options_.require_footer) break;
      throw McapError(pos,
                      "truncated: file ends without a Data End or "
                      "Footer record");
    }
    const RecordSpan rec = FrameRecord(bytes_, pos, 0, "the file");
    const std::string name = internal::OpcodeName(rec.opcode);
    ByteReader r(rec.content, pos + 9, name.c_str());
    const auto op = static_cast<Opcode>(rec.opcode);
    if (op != Opcode::kMessageIndex) FinishPendingChunk();
    if (op == Opcode::kDataEnd) {
      const std::uint32_t stored = r.U32();
      if (options_.validate_crcs && stored != 0) {
        const std::uint32_t computed = ComputeCrc32(bytes_.data(), pos);
        if (computed != stored) {
          // Name the bad chunk when it is one, as the eager scan does.
          if (!options_.check_chunks_on_open) return RescanEagerly();
          throw McapError(pos, "data section CRC mismatch (Data End says " +
                                   Hex(stored) + ", bytes give " +
                                   Hex(computed) + ")");
        }
      }
      ScanSummary(pos + rec.total_length(), pos);
      break;
    }
    if (op == Opcode::kFooter) {
      ScanSummary(pos, pos);
      break;
    }
    switch (op) {
      case Opcode::kHeader:
        throw McapError(pos, "a second Header record");
      case Opcode::kSchema:
        AddSchema(internal::ParseSchema(r), pos);
        break;
      case Opcode::kChannel:
        AddChannel(internal::ParseChannel(r), pos);
        break;
      case Opcode::kMessage: {
        const MessageView m = internal::ParseMessage(r);
        if (channels_.count(m.channel_id) == 0) {
          throw McapError(pos, "message on channel " +
                                   std::to_string(m.channel_id) +
                                   ", which is not defined before it");
        }
        messages_.push_back({m.log_time, kNoChunk, pos, m.channel_id});
        break;
      }
      case Opcode::kChunk: {
        const internal::ChunkRecord c = internal::ParseChunk(r);
        const auto number = static_cast<std::uint32_t>(chunks_.size());
        ChunkRef& ref = chunks_.emplace_back();
        ref.offset = pos;
        ref.compression = c.compression;
        ref.compressed = c.records;
        ref.uncompressed_size = c.uncompressed_size;
        ref.uncompressed_crc = c.uncompressed_crc;
        chunk_offsets.insert(pos);
        if (!options_.check_chunks_on_open) {
          // The same checks Decompress makes before decompressing.
          internal::CheckChunkHeader(c.compression, c.uncompressed_size, pos);
          pending_chunk_ = number;
          break;
        }
        decompressor.Decompress(c.compression, c.records, c.uncompressed_size,
                                pos, &buffer);
        if (options_.validate_crcs && c.uncompressed_crc != 0) {
          const std::uint32_t computed =
              ComputeCrc32(buffer.data(), buffer.size());
          if (computed != c.uncompressed_crc) {
            throw McapError(pos, "chunk CRC mismatch (chunk says " +
                                     Hex(c.uncompressed_crc) +
                                     ", decompressed records give " +
                                     Hex(computed) + ")");
          }
        }
        ScanChunk(pos, number, buffer);
        break;
      }
      case Opcode::kMessageIndex: {
        if (!pending_chunk_) break;  // Not after a chunk: ignored.
        ChunkRef& chunk = chunks_[*pending_chunk_];
        try {
          const std::uint16_t channel = r.U16();
          const std::uint32_t n = r.U32();
          ByteReader entries = r.Sub(n, "records");
          while (!entries.AtEnd()) {
            const std::uint64_t log_time = entries.U64();
            const std::uint64_t offset = entries.U64();
            chunk.indexed.push_back(
                {log_time, *pending_chunk_, offset, channel});
          }
        } catch (const McapError&) {
          chunk.index_unusable = true;  // Open checks the chunk instead.
        }
        break;
      }
      case Opcode::kMetadata:
        metadata_.push_back(internal::ParseMetadata(r));
        break;
      case Opcode::kAttachment: {
        r.U64();
        r.U64();
        r.String("name");
        r.String("media_type");
        const std::uint64_t n = r.U64();
        r.Bytes(n, "data");
        const std::uint64_t crc_covers = r.offset() - (pos + 9);
        const std::uint32_t stored = r.U32();
        if (options_.validate_crcs && stored != 0) {
          const std::uint32_t computed =
              ComputeCrc32(rec.content.data(), crc_covers);
          if (computed != stored) {
            throw McapError(pos, "attachment CRC mismatch (record says " +
                                     Hex(stored) + ", bytes give " +
                                     Hex(computed) + ")");
          }
        }
        ++statistics_.attachment_count;
        break;
      }
      default:
        break;  // Indexes are rebuilt from the records; unknown: skipped.
    }
    pos += rec.total_length();
  }

  if (!options_.check_chunks_on_open && !DeferredChunksUsable()) {
    // An index Open cannot trust or use: check every chunk here instead,
    // exactly as with check_chunks_on_open.
    return RescanEagerly();
  }

  // Statistics of what was read.
  statistics_.message_count = messages_.size();
  statistics_.schema_count = static_cast<std::uint16_t>(schemas_.size());
  statistics_.channel_count = static_cast<std::uint32_t>(channels_.size());
  statistics_.metadata_count = static_cast<std::uint32_t>(metadata_.size());
  statistics_.chunk_count = static_cast<std::uint32_t>(chunks_.size());
  for (const auto& [id, c] : channels_) statistics_.channel_message_counts[id];
  for (std::size_t i = 0; i < messages_.size(); ++i) {
    const MessageRef& m = messages_[i];
    if (i == 0 || m.log_time < statistics_.message_start_time) {
      statistics_.message_start_time = m.log_time;
    }
    if (i == 0 || m.log_time > statistics_.message_end_time) {
      statistics_.message_end_time = m.log_time;
    }
    ++statistics_.channel_message_counts[m.channel_id];
  }
  std::stable_sort(messages_.begin(), messages_.end(),
                   [](const MessageRef& a, const MessageRef& b) {
                     return a.log_time < b.log_time;
                   });
  for (const ChunkIndex& ci : chunk_indexes_) {
    if (chunk_offsets.count(ci.chunk_start_offset) == 0) {
      throw McapError(ci.chunk_start_offset,
                      "a Chunk Index points here, but no chunk starts here");
    }
  }
}

void McapReader::ScanSummary(std::uint64_t pos, std::uint64_t data_end_offset) {
  const std::uint64_t size = bytes_.size();
  const std::uint64_t summary_begin = pos;
  // First frame every record up to the Footer and check the Footer, the
  // trailing magic and the summary CRC, so a damaged summary is reported
  // as such before its records are interpreted.
  std::vector<RecordSpan> records;
  while (true) {
    if (pos == size) {
      if (!options_.require_footer) break;
      throw McapError(pos, "truncated: file ends without a Footer record");
    }
    const RecordSpan rec = FrameRecord(bytes_, pos, 0, "the file");
    if (rec.opcode != static_cast<std::uint8_t>(Opcode::kFooter)) {
      records.push_back(rec);
      pos += rec.total_length();
      continue;
    }
    const internal::FooterRecord f =
        internal::ParseFooter(ByteReader(rec.content, pos + 9, "Footer"));
    const std::uint64_t end = pos + rec.total_length();
    if (size - end < 8) {
      throw McapError(end, "truncated: the trailing magic is missing");
    }
    if (size - end > 8 || !std::equal(std::begin(kMagic), std::end(kMagic),
                                      bytes_.begin() + end)) {
      throw McapError(end, size - end > 8 ? "bytes after the trailing magic"
                                          : "bad trailing magic");
    }
    if (f.summary_start != 0 &&
        (f.summary_start < data_end_offset || f.summary_start > pos)) {
      throw McapError(pos, "Footer's summary_start " +
                               std::to_string(f.summary_start) +
                               " is outside the summary section");
    }
    if (options_.validate_crcs && f.summary_crc != 0 && f.summary_start != 0) {
      // From the summary start through the footer's summary_offset_start.
      const std::uint64_t covered_end = pos + 9 + 16;
      const std::uint32_t computed = ComputeCrc32(
          bytes_.data() + f.summary_start, covered_end - f.summary_start);
      if (computed != f.summary_crc) {
        throw McapError(pos, "summary CRC mismatch (Footer says " +
                                 Hex(f.summary_crc) + ", bytes give " +
                                 Hex(computed) + ")");
      }
    }
    break;
  }
  has_summary_ = pos > summary_begin;
  for (const RecordSpan& rec : records) {
    const std::string name = internal::OpcodeName(rec.opcode);
    ByteReader r(rec.content, rec.offset + 9, name.c_str());
    switch (static_cast<Opcode>(rec.opcode)) {
      case Opcode::kSchema:
        AddSchema(internal::ParseSchema(r), rec.offset);
        break;
      case Opcode::kChannel:
        AddChannel(internal::ParseChannel(r), rec.offset);
        break;
      case Opcode::kStatistics:
        stored_statistics_ = internal::ParseStatistics(r);
        break;
      case Opcode::kChunkIndex:
        chunk_indexes_.push_back(internal::ParseChunkIndex(r));
        break;
      case Opcode::kMessage:
      case Opcode::kChunk:
        throw McapError(rec.offset, name + " record in the summary section");
      default:
        break;  // Other indexes, offsets and unknown records: skipped.
    }
  }
}

namespace {

// Decompresses a file's chunks on threads of their own, in the order a
// pass over the messages first needs them and at most kAhead ahead of it,
// so that the pass parses one chunk while the next are decompressed and
// checked.
class ChunkPrefetch {
 public:
  using Load = std::function<void(internal::Decompressor*, std::uint32_t,
                                  std::vector<std::uint8_t>*)>;

  // `capacity`: the largest chunk's records, the size every buffer is
  // given once (no reallocation, copy or page faults after that).
  ChunkPrefetch(std::vector<std::uint32_t> order, std::size_t capacity,
                int workers, Load load)
      : order_(std::move(order)),
        capacity_(capacity),
        load_(std::move(load)),
        slots_(order_.size()) {
    for (int w = 0; w < workers; ++w) threads_.emplace_back([this] { Run(); });
  }
  ~ChunkPrefetch() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    for (std::thread& t : threads_) t.join();
  }
  ChunkPrefetch(const ChunkPrefetch&) = delete;
  ChunkPrefetch& operator=(const ChunkPrefetch&) = delete;

  // Whether `chunk` is the next one the pass has not taken yet.
  bool IsNext(std::uint32_t chunk) const {
    return taken_ < order_.size() && order_[taken_] == chunk;
  }
  // The next chunk's records, decompressed and checked; rethrows what
  // loading it threw. `spare` is a buffer the threads may reuse.
  std::vector<std::uint8_t> Take(std::vector<std::uint8_t> spare) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (spare.capacity() > 0) spares_.push_back(std::move(spare));
    cv_.notify_all();
    cv_.wait(lock, [this] { return slots_[taken_].done; });
    Slot r = std::move(slots_[taken_]);
    ++taken_;
    cv_.notify_all();
    if (r.error) std::rethrow_exception(r.error);
    return std::move(r.records);
  }

 private:
  static constexpr std::size_t kAhead = 3;
  struct Slot {
    bool done = false;
    std::vector<std::uint8_t> records;
    std::exception_ptr error;
  };

  // Each thread takes the next chunk no other has taken, while that is
  // fewer than kAhead past the pass.
  void Run() {
    internal::Decompressor decompressor;
    for (;;) {
      std::size_t i = 0;
      std::vector<std::uint8_t> buffer;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [this] {
          return stop_ || next_ >= order_.size() || next_ < taken_ + kAhead;
        });
        if (stop_ || next_ >= order_.size()) return;
        i = next_++;
        if (!spares_.empty()) {
          buffer = std::move(spares_.back());
          spares_.pop_back();
        }
      }
      if (buffer.capacity() < capacity_) {
        buffer.clear();  // Nothing to copy when it grows.
        buffer.reserve(capacity_);
      }
      Slot r;
      try {
        load_(&decompressor, order_[i], &buffer);
        r.records = std::move(buffer);
      } catch (...) {
        r.error = std::current_exception();  // The pass throws it there.
      }
      r.done = true;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        slots_[i] = std::move(r);
      }
      cv_.notify_all();
    }
  }

  const std::vector<std::uint32_t> order_;
  const std::size_t capacity_;
  const Load load_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<Slot> slots_;  // By place in order_.
  std::size_t taken_ = 0;    // Slots the pass took (it alone writes it).
  std::size_t next_ = 0;     // The next slot a thread fills.
  std::vector<std::vector<std::uint8_t>> spares_;
  bool stop_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace

void McapReader::ForEachMessage(
    const std::function<void(const MessageView&)>& visit) const {
  internal::Decompressor decompressor;
  // The chunks in the order the pass first needs them: with two or more,
  // each is decompressed ahead on a thread of its own.
  std::vector<std::uint32_t> order;
  std::size_t largest = 0;
  {
    std::vector<bool> seen(chunks_.size(), false);
    for (const MessageRef& ref : messages_) {
      if (ref.chunk != kNoChunk && !seen[ref.chunk]) {
        seen[ref.chunk] = true;
        order.push_back(ref.chunk);
        largest = std::max<std::size_t>(largest,
                                        chunks_[ref.chunk].uncompressed_size);
      }
    }
  }
  std::optional<ChunkPrefetch> prefetch;
  if (options_.prefetch_chunks && order.size() >= 2) {
    // Two threads: decompressing and checking a chunk takes about twice
    // as long as a typical pass parses it.
    prefetch.emplace(
        std::move(order), largest, 2,
        [this](internal::Decompressor* d, std::uint32_t n,
               std::vector<std::uint8_t>* out) { LoadChunk(d, n, out); });
  }
  // A few decompressed chunks, most recently used first: chunks whose log
  // times overlap are visited alternately. An evicted chunk's buffer is
  // reused for the next one (no new allocation, page faults or zeroing).
  constexpr std::size_t kCacheSize = 4;
  std::vector<std::pair<std::uint32_t, std::vector<std::uint8_t>>> cache;
  for (const MessageRef& ref : messages_) {
    std::span<const std::uint8_t> source = bytes_;
    if (ref.chunk != kNoChunk) {
      auto it = std::find_if(cache.begin(), cache.end(), [&](const auto& e) {
        return e.first == ref.chunk;
      });
      if (it == cache.end()) {
        std::vector<std::uint8_t> buffer;
        if (cache.size() == kCacheSize) {
          buffer = std::move(cache.back().second);
          cache.pop_back();
        }
        if (prefetch && prefetch->IsNext(ref.chunk)) {
          buffer = prefetch->Take(std::move(buffer));
        } else {
          // Evicted before and needed again.
          LoadChunk(&decompressor, ref.chunk, &buffer);
        }
        cache.emplace(cache.begin(), ref.chunk, std::move(buffer));
      } else if (it != cache.begin()) {
        std::rotate(cache.begin(), it, it + 1);
      }
      source = cache.front().second;
    }
    const RecordSpan rec = FrameRecord(source, ref.offset, 0, "the records");
    visit(internal::ParseMessage(ByteReader(rec.content, 0, "Message")));
  }
  // Deferred chunks without messages are checked too, so every chunk of
  // the file has been checked once ForEachMessage returns.
  std::vector<std::uint8_t> buffer;
  for (std::uint32_t i = 0; i < chunks_.size(); ++i) {
    if (chunks_[i].deferred && chunks_[i].indexed.empty()) {
      LoadChunk(&decompressor, i, &buffer);
    }
  }
}

}  // namespace tendril::mcap
