#include "aeroact/recording/mcap.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>

namespace aeroact::recording {
namespace {

constexpr std::array<uint8_t, 8> kMagic{0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Opcode : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

std::array<uint32_t, 256> make_crc_table() {
  std::array<uint32_t, 256> table{};
  for (uint32_t n = 0; n < 256; ++n) {
    uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[n] = c;
  }
  return table;
}

// Little-endian record content, the way the spec lays out its fields.
class Bytes {
 public:
  Bytes& u8(uint8_t v) {
    out_.push_back(v);
    return *this;
  }
  Bytes& u16(uint16_t v) { return le(v, 2); }
  Bytes& u32(uint32_t v) { return le(v, 4); }
  Bytes& u64(uint64_t v) { return le(v, 8); }
  Bytes& str(const std::string& s) {
    u32(static_cast<uint32_t>(s.size()));
    out_.insert(out_.end(), s.begin(), s.end());
    return *this;
  }
  Bytes& raw(std::span<const uint8_t> b) {
    out_.insert(out_.end(), b.begin(), b.end());
    return *this;
  }
  Bytes& string_map(const std::map<std::string, std::string>& m) {
    Bytes inner;
    for (const auto& [k, v] : m) inner.str(k).str(v);
    u32(static_cast<uint32_t>(inner.out_.size()));
    return raw(inner.out_);
  }
  // opcode, uint64 length, content
  std::vector<uint8_t> record(uint8_t opcode) const {
    Bytes r;
    r.u8(opcode).u64(out_.size()).raw(out_);
    return std::move(r.out_);
  }
  const std::vector<uint8_t>& data() const { return out_; }

 private:
  Bytes& le(uint64_t v, int n) {
    for (int i = 0; i < n; ++i) out_.push_back(static_cast<uint8_t>(v >> (8 * i)));
    return *this;
  }
  std::vector<uint8_t> out_;
};

// Bounds-checked reading of record content; throws McapError naming what ran short.
class Cursor {
 public:
  Cursor(std::span<const uint8_t> data, std::string what) : data_(data), what_(std::move(what)) {}
  uint8_t u8() { return static_cast<uint8_t>(le(1)); }
  uint16_t u16() { return static_cast<uint16_t>(le(2)); }
  uint32_t u32() { return static_cast<uint32_t>(le(4)); }
  uint64_t u64() { return le(8); }
  std::string str() {
    const uint32_t n = u32();
    auto b = take(n);
    return std::string(b.begin(), b.end());
  }
  std::span<const uint8_t> take(uint64_t n) {
    if (n > data_.size() - pos_) throw McapError(what_ + ": field runs past the end of the record");
    auto s = data_.subspan(pos_, n);
    pos_ += n;
    return s;
  }
  std::map<std::string, std::string> string_map() {
    Cursor inner(take(u32()), what_);
    std::map<std::string, std::string> m;
    while (!inner.done()) {
      auto k = inner.str();
      m[k] = inner.str();
    }
    return m;
  }
  std::span<const uint8_t> rest() { return take(data_.size() - pos_); }
  bool done() const { return pos_ == data_.size(); }

 private:
  uint64_t le(int n) {
    auto b = take(n);
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= static_cast<uint64_t>(b[i]) << (8 * i);
    return v;
  }
  std::span<const uint8_t> data_;
  size_t pos_ = 0;
  std::string what_;
};

std::vector<uint8_t> schema_record(const McapSchema& s) {
  Bytes b;
  b.u16(s.id).str(s.name).str(s.encoding).str(s.data);
  return b.record(kSchema);
}

std::vector<uint8_t> channel_record(const McapChannel& c) {
  Bytes b;
  b.u16(c.id).u16(c.schema_id).str(c.topic).str(c.message_encoding).string_map(c.metadata);
  return b.record(kChannel);
}

}  // namespace

uint32_t crc32(std::span<const uint8_t> data, uint32_t crc) {
  static const auto table = make_crc_table();
  crc ^= 0xFFFFFFFFu;
  for (uint8_t b : data) crc = table[(crc ^ b) & 0xFF] ^ (crc >> 8);
  return crc ^ 0xFFFFFFFFu;
}

// ---- writer

McapWriter::McapWriter(const std::string& path, McapWriterOptions options) : path_(path), options_(std::move(options)) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw McapError("cannot write " + path + ": " + std::strerror(errno));
  put({kMagic.begin(), kMagic.end()});
  Bytes h;
  h.str(options_.profile).str(options_.library);
  put(h.record(kHeader));
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (...) {  // a destructor must not throw; close() explicitly to see the error
  }
}

void McapWriter::put(const std::vector<uint8_t>& bytes) {
  if (!file_) throw McapError(path_ + " is closed");
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    throw McapError("cannot write " + path_ + ": " + std::strerror(errno));
  crc_ = crc32(bytes, crc_);
  offset_ += bytes.size();
}

uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  McapSchema s{static_cast<uint16_t>(schemas_.size() + 1), name, encoding, data};  // 0 means "no schema"
  const auto rec = schema_record(s);
  chunk_.insert(chunk_.end(), rec.begin(), rec.end());
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

uint16_t McapWriter::add_channel(const std::string& topic, uint16_t schema_id, const std::string& message_encoding,
                                 const std::map<std::string, std::string>& metadata) {
  if (schema_id > schemas_.size())
    throw McapError("channel " + topic + ": unknown schema id " + std::to_string(schema_id));
  McapChannel c{static_cast<uint16_t>(channels_.size()), schema_id, topic, message_encoding, metadata};
  const auto rec = channel_record(c);
  chunk_.insert(chunk_.end(), rec.begin(), rec.end());
  channels_.push_back(std::move(c));
  return channels_.back().id;
}

void McapWriter::write(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time,
                       std::span<const uint8_t> data) {
  if (channel_id >= channels_.size()) throw McapError("message on unknown channel " + std::to_string(channel_id));
  Bytes b;
  b.u16(channel_id).u32(sequence).u64(log_time).u64(publish_time).raw(data);
  if (chunk_index_.empty()) chunk_start_ = chunk_end_ = log_time;
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  chunk_index_[channel_id].emplace_back(log_time, chunk_.size());
  const auto rec = b.record(kMessage);
  chunk_.insert(chunk_.end(), rec.begin(), rec.end());
  if (message_count_ == 0) first_time_ = last_time_ = log_time;
  first_time_ = std::min(first_time_, log_time);
  last_time_ = std::max(last_time_, log_time);
  ++message_count_;
  ++channel_counts_[channel_id];
  if (chunk_.size() >= options_.chunk_size) finish_chunk();
}

void McapWriter::finish_chunk() {
  if (chunk_.empty()) return;
  Bytes c;
  c.u64(chunk_start_).u64(chunk_end_).u64(chunk_.size()).u32(crc32(chunk_)).str("").u64(chunk_.size()).raw(chunk_);
  ChunkIndexEntry entry{chunk_start_, chunk_end_, offset_, 0, {}, 0, chunk_.size()};
  const auto rec = c.record(kChunk);
  put(rec);
  entry.length = rec.size();
  const uint64_t index_start = offset_;
  for (auto& [channel, entries] : chunk_index_) {
    std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    Bytes m;
    m.u16(channel).u32(static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) m.u64(t).u64(off);
    entry.message_index_offsets[channel] = offset_;
    put(m.record(kMessageIndex));
  }
  entry.message_index_length = offset_ - index_start;
  chunk_indexes_.push_back(std::move(entry));
  chunk_.clear();
  chunk_index_.clear();
  chunk_start_ = chunk_end_ = 0;
}

void McapWriter::add_metadata(const std::string& name, const std::map<std::string, std::string>& metadata) {
  finish_chunk();  // metadata records live outside chunks
  Bytes b;
  b.str(name).string_map(metadata);
  const uint64_t at = offset_;
  const auto rec = b.record(kMetadata);
  put(rec);
  metadata_indexes_.push_back({at, rec.size(), name});
}

void McapWriter::flush() {
  finish_chunk();
  if (file_) std::fflush(file_);
}

void McapWriter::close() {
  if (!file_) return;
  finish_chunk();
  Bytes end;
  end.u32(crc_);
  put(end.record(kDataEnd));

  // Summary: each group of records, then an offset record per group, then the footer.
  const uint64_t summary_start = offset_;
  crc_ = 0;  // from here on: the summary's CRC
  std::vector<std::tuple<uint8_t, uint64_t, uint64_t>> groups;
  auto group = [&](uint8_t opcode, const std::vector<std::vector<uint8_t>>& records) {
    if (records.empty()) return;
    const uint64_t start = offset_;
    for (const auto& r : records) put(r);
    groups.emplace_back(opcode, start, offset_ - start);
  };
  std::vector<std::vector<uint8_t>> recs;
  for (const auto& s : schemas_) recs.push_back(schema_record(s));
  group(kSchema, recs);
  recs.clear();
  for (const auto& c : channels_) recs.push_back(channel_record(c));
  group(kChannel, recs);
  recs.clear();
  {
    Bytes b;
    b.u64(message_count_).u16(static_cast<uint16_t>(schemas_.size())).u32(static_cast<uint32_t>(channels_.size()));
    b.u32(0).u32(static_cast<uint32_t>(metadata_indexes_.size())).u32(static_cast<uint32_t>(chunk_indexes_.size()));
    b.u64(first_time_).u64(last_time_);
    b.u32(static_cast<uint32_t>(channel_counts_.size() * 10));
    for (const auto& [id, n] : channel_counts_) b.u16(id).u64(n);
    recs.push_back(b.record(kStatistics));
  }
  group(kStatistics, recs);
  recs.clear();
  for (const auto& e : chunk_indexes_) {
    Bytes b;
    b.u64(e.start_time).u64(e.end_time).u64(e.offset).u64(e.length);
    b.u32(static_cast<uint32_t>(e.message_index_offsets.size() * 10));
    for (const auto& [id, off] : e.message_index_offsets) b.u16(id).u64(off);
    b.u64(e.message_index_length).str("").u64(e.size).u64(e.size);
    recs.push_back(b.record(kChunkIndex));
  }
  group(kChunkIndex, recs);
  recs.clear();
  for (const auto& m : metadata_indexes_) {
    Bytes b;
    b.u64(m.offset).u64(m.length).str(m.name);
    recs.push_back(b.record(kMetadataIndex));
  }
  group(kMetadataIndex, recs);
  const uint64_t summary_offset_start = offset_;
  for (const auto& [opcode, start, length] : groups) {
    Bytes b;
    b.u8(opcode).u64(start).u64(length);
    put(b.record(kSummaryOffset));
  }
  // The footer's CRC covers the summary up to and including its own summary_offset_start.
  Bytes head;
  head.u8(kFooter).u64(20).u64(summary_start).u64(summary_offset_start);
  const uint32_t summary_crc = crc32(head.data(), crc_);
  Bytes footer = head;
  footer.u32(summary_crc);
  put(footer.data());
  put({kMagic.begin(), kMagic.end()});
  const bool ok = std::fflush(file_) == 0;
  std::fclose(file_);
  file_ = nullptr;
  if (!ok) throw McapError("cannot write " + path_ + ": " + std::strerror(errno));
}

// ---- reader

namespace {

void read_records(std::span<const uint8_t> data, McapFile& out, bool in_chunk, const std::string& where);

void read_record(uint8_t opcode, std::span<const uint8_t> content, McapFile& out, bool in_chunk,
                 const std::string& where) {
  Cursor c(content, where);
  switch (opcode) {
    case kHeader:
      out.profile = c.str();
      out.library = c.str();
      break;
    case kSchema: {
      McapSchema s;
      s.id = c.u16();
      s.name = c.str();
      s.encoding = c.str();
      s.data = c.str();
      out.schemas[s.id] = std::move(s);
      break;
    }
    case kChannel: {
      McapChannel ch;
      ch.id = c.u16();
      ch.schema_id = c.u16();
      ch.topic = c.str();
      ch.message_encoding = c.str();
      ch.metadata = c.string_map();
      if (ch.schema_id != 0 && !out.schemas.count(ch.schema_id))
        throw McapError(where + ": channel " + ch.topic + " names schema " + std::to_string(ch.schema_id) +
                        ", which comes nowhere before it");
      out.channels[ch.id] = std::move(ch);
      break;
    }
    case kMessage: {
      McapMessage m;
      m.channel_id = c.u16();
      m.sequence = c.u32();
      m.log_time = c.u64();
      m.publish_time = c.u64();
      auto d = c.rest();
      m.data.assign(d.begin(), d.end());
      if (!out.channels.count(m.channel_id))
        throw McapError(where + ": message on channel " + std::to_string(m.channel_id) +
                        ", which comes nowhere before it");
      out.messages.push_back(std::move(m));
      break;
    }
    case kChunk: {
      if (in_chunk) throw McapError(where + ": a chunk inside a chunk");
      c.u64(), c.u64();
      const uint64_t size = c.u64();
      const uint32_t crc = c.u32();
      const std::string compression = c.str();
      auto records = c.take(c.u64());
      if (!compression.empty())
        throw McapError(where + ": chunk compressed with '" + compression +
                        "' (this reader takes uncompressed chunks; `mcap convert` can decompress)");
      if (records.size() != size) throw McapError(where + ": chunk size differs from its records");
      if (crc != 0 && crc32(records) != crc) throw McapError(where + ": chunk CRC mismatch (the file is damaged)");
      read_records(records, out, true, where + " (chunk)");
      break;
    }
    case kMetadata: {
      auto name = c.str();
      out.metadata[name] = c.string_map();
      break;
    }
    default:  // indexes, statistics, attachments, summary records: nothing to collect
      break;
  }
}

void read_records(std::span<const uint8_t> data, McapFile& out, bool in_chunk, const std::string& where) {
  Cursor c(data, where);
  while (!c.done()) {
    const uint8_t opcode = c.u8();
    const uint64_t length = c.u64();
    read_record(opcode, c.take(length), out, in_chunk, where);
  }
}

}  // namespace

McapFile read_mcap(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw McapError("cannot read " + path + ": " + std::strerror(errno));
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parse_mcap(bytes, path);
}

McapFile parse_mcap(std::span<const uint8_t> bytes, const std::string& path) {
  if (bytes.size() < kMagic.size() || !std::equal(kMagic.begin(), kMagic.end(), bytes.begin()))
    throw McapError(path + " is not an MCAP file (no MCAP magic at its start)");
  McapFile out;
  size_t pos = kMagic.size();
  uint32_t crc = crc32(std::span(bytes).first(pos));
  bool in_summary = false;
  while (true) {
    if (bytes.size() - pos < 9) {
      out.truncated = true;
      out.truncation = "the file ends at byte " + std::to_string(bytes.size()) + " without a footer";
      break;
    }
    const uint8_t opcode = bytes[pos];
    uint64_t length = 0;
    for (int i = 0; i < 8; ++i) length |= static_cast<uint64_t>(bytes[pos + 1 + i]) << (8 * i);
    const std::string where = path + " at byte " + std::to_string(pos);
    if (length > bytes.size() - pos - 9) {
      out.truncated = true;
      out.truncation = where + ": record of " + std::to_string(length) + " bytes runs past the end of the file";
      break;
    }
    auto content = std::span(bytes).subspan(pos + 9, length);
    if (opcode == kFooter) {
      if (bytes.size() - pos - 9 - length < kMagic.size() ||
          !std::equal(kMagic.begin(), kMagic.end(), bytes.begin() + static_cast<long>(pos + 9 + length)))
        throw McapError(where + ": no closing magic after the footer");
      break;
    }
    if (opcode == kDataEnd) {
      Cursor c(content, where);
      const uint32_t expected = c.u32();
      if (expected != 0 && expected != crc)
        throw McapError(where + ": data section CRC mismatch (the file is damaged)");
      in_summary = true;
      out.has_summary = true;
    } else if (!in_summary) {
      read_record(opcode, content, out, false, where);
    }
    crc = crc32(std::span(bytes).subspan(pos, 9 + length), crc);
    pos += 9 + length;
  }
  return out;
}

}  // namespace aeroact::recording
