#pragma once
// An MCAP file (https://mcap.dev/spec, version 0), the ROS 2 default bag format: magic,
// header, schema and channel records (ids from 1: readers take 0 for "none"), messages in
// chunks (compressed as the caller's ChunkCompression says, each with its uncompressed CRC-32
// and a message index per channel), data end with the data section's CRC, and a summary
// (schemas, channels, statistics, chunk indexes) with summary offsets and the footer's CRC,
// so readers can seek by time and check every byte. Write errors (a full disk) throw naming
// the file; a file closed by close() is complete, one cut short has whole chunks up to the cut.
#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace vimu::host::logging {

// CRC-32 (ISO-HDLC, zlib's: reflected 0xEDB88320, init and xorout 0xFFFFFFFF), slicing by 8.
std::uint32_t crc32_update(std::uint32_t crc, std::span<const std::uint8_t> bytes);  // start and end with ~crc
std::uint32_t crc32(std::span<const std::uint8_t> bytes);

// How chunks are compressed: MCAP's name for it ("" none, "lz4" an LZ4 frame, "zstd" a Zstandard
// frame) and the function that compresses a chunk's records (not called for ""). The library
// links no compressor: the caller brings it (the vimu program's table: io/mcap_compression).
struct ChunkCompression {
  std::string name;
  std::function<std::vector<std::uint8_t>(std::span<const std::uint8_t> records)> compress;
};

class McapWriter {
 public:
  // Creates (truncates) `path` with profile "ros2"; a chunk is closed at chunk_bytes (uncompressed).
  explicit McapWriter(const std::string& path, ChunkCompression compression = {}, std::size_t chunk_bytes = std::size_t{4} << 20U);
  ~McapWriter();  // closes if close() was not called (errors then are lost: call close())
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view text);
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  void write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns, std::span<const std::uint8_t> data);
  void flush_chunk();  // ends the open chunk now (a live recorder bounds what a crash can lose)
  void close();        // the summary and footer; throws on a write error
  std::uint64_t messages() const { return message_count_; }
  const std::string& path() const { return path_; }

 private:
  struct ChunkIndex {
    std::uint64_t start_time = 0, end_time = 0, offset = 0, length = 0, index_length = 0, records_size = 0, compressed_size = 0;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
  };
  void emit(std::span<const std::uint8_t> bytes);  // to the file, counted in the data CRC when in the data section
  void emit_record(std::uint8_t opcode, const std::vector<std::uint8_t>& content);

  std::string path_;
  std::FILE* file_ = nullptr;
  ChunkCompression compression_;
  std::size_t chunk_bytes_;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0xFFFFFFFFU;
  bool in_data_section_ = true;
  std::vector<std::vector<std::uint8_t>> schema_records_, channel_records_;
  std::vector<std::uint8_t> chunk_;                                                            // the open chunk's records
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;  // channel -> (time, offset)
  std::uint64_t chunk_start_time_ = 0, chunk_end_time_ = 0;
  std::vector<ChunkIndex> chunks_;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::map<std::uint16_t, std::uint32_t> sequences_;
  std::uint64_t message_count_ = 0, first_time_ = 0, last_time_ = 0;
  bool closed_ = false;
};

}  // namespace vimu::host::logging
