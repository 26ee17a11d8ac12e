#pragma once
// MCAP files (https://mcap.dev/spec), written and read by our own small implementation (Debian
// has no C++ MCAP package). What we write: magic, header (profile "ros2"), chunks of records
// (uncompressed) each followed by its message indexes, data end with the data section's CRC,
// then a summary (schemas, channels, statistics, chunk indexes, metadata indexes) with summary
// offsets and a footer whose CRC covers it. Payloads are whatever the caller gives; recordings
// of the stack store CDR with the IDL embedded as each channel's schema (encoding "omgidl").
// tests/mcap checks our files with the official reader (@mcap/core).
#include <cstdint>
#include <cstdio>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace aeroact::recording {

class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

uint32_t crc32(std::span<const uint8_t> data, uint32_t crc = 0);  // CRC-32 (IEEE), as MCAP uses

struct McapSchema {
  uint16_t id = 0;
  std::string name, encoding;
  std::string data;
};

struct McapChannel {
  uint16_t id = 0;
  uint16_t schema_id = 0;
  std::string topic, message_encoding;
  std::map<std::string, std::string> metadata;
};

struct McapMessage {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0;      // ns: when the recorder received it
  uint64_t publish_time = 0;  // ns: when it was sent (the DDS source timestamp)
  std::vector<uint8_t> data;
};

struct McapWriterOptions {
  std::string profile = "ros2";
  std::string library = "aeroact-recording";
  size_t chunk_size = 1 << 20;  // bytes of records per chunk before it is written out
};

// Not thread-safe: the recorder serialises its callbacks.
class McapWriter {
 public:
  McapWriter(const std::string& path, McapWriterOptions options = {});
  ~McapWriter();  // closes (writes the summary) if close() was not called
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  uint16_t add_channel(const std::string& topic, uint16_t schema_id, const std::string& message_encoding,
                       const std::map<std::string, std::string>& metadata = {});
  void write(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time,
             std::span<const uint8_t> data);
  void add_metadata(const std::string& name, const std::map<std::string, std::string>& metadata);
  void flush();  // writes the open chunk out (a crash after this loses nothing written before)
  void close();

  uint64_t message_count() const { return message_count_; }
  uint64_t bytes_written() const { return offset_; }
  const std::string& path() const { return path_; }

 private:
  struct ChunkIndexEntry {
    uint64_t start_time, end_time, offset, length;
    std::map<uint16_t, uint64_t> message_index_offsets;
    uint64_t message_index_length, size;
  };
  struct MetadataIndexEntry {
    uint64_t offset, length;
    std::string name;
  };
  void put(const std::vector<uint8_t>& bytes);
  void finish_chunk();

  std::string path_;
  McapWriterOptions options_;
  std::FILE* file_ = nullptr;
  uint64_t offset_ = 0;
  uint32_t crc_ = 0;  // running CRC of the section being written (data, then summary)
  std::vector<McapSchema> schemas_;
  std::vector<McapChannel> channels_;
  std::vector<uint8_t> chunk_;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;  // channel -> (time, offset)
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::vector<ChunkIndexEntry> chunk_indexes_;
  std::vector<MetadataIndexEntry> metadata_indexes_;
  std::map<uint16_t, uint64_t> channel_counts_;
  uint64_t message_count_ = 0, first_time_ = 0, last_time_ = 0;
};

// Reads a whole file: every record is checked (lengths, CRCs where present) and a file that is
// truncated (a recorder killed mid-flight) still yields what was written before the cut, with
// `truncated` set. Compressed chunks (lz4, zstd: other writers) are refused with their name.
struct McapFile {
  std::string profile, library;
  std::map<uint16_t, McapSchema> schemas;
  std::map<uint16_t, McapChannel> channels;
  std::vector<McapMessage> messages;  // in file order
  std::map<std::string, std::map<std::string, std::string>> metadata;
  bool has_summary = false;
  bool truncated = false;
  std::string truncation;  // what was wrong where the data stopped
};

McapFile read_mcap(const std::string& path);
// The same from bytes in memory (`origin` names them in errors).
McapFile parse_mcap(std::span<const uint8_t> bytes, const std::string& origin);

}  // namespace aeroact::recording
