#include "vimu/host/logging/mcap_writer.hpp"

#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <utility>

#include "vimu/protocol/crc.hpp"

namespace vimu::host::logging {
namespace {

// Slicing-by-8 tables: kTables[k][b] is the CRC of byte b followed by k zero bytes.
constexpr std::array<std::array<std::uint32_t, 256>, 8> make_tables() {
  std::array<std::array<std::uint32_t, 256>, 8> t{};
  t[0] = protocol::crc_detail::make_crc32_reflected_table(0xEDB88320U);
  for (std::size_t k = 1; k < 8; ++k) {
    for (std::size_t i = 0; i < 256; ++i) t[k][i] = (t[k - 1][i] >> 8U) ^ t[0][t[k - 1][i] & 0xFFU];
  }
  return t;
}
constexpr auto kTables = make_tables();

constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// Little-endian record fields.
struct Fields {
  std::vector<std::uint8_t>& out;
  template <class T>
  Fields& integer(T value) {
    for (std::size_t i = 0; i < sizeof(T); ++i) out.push_back(static_cast<std::uint8_t>(static_cast<std::uint64_t>(value) >> (8U * i)));
    return *this;
  }
  Fields& bytes(std::span<const std::uint8_t> data) {
    if (data.empty()) return *this;
    const std::size_t at = out.size();
    out.resize(at + data.size());
    std::memcpy(out.data() + at, data.data(), data.size());
    return *this;
  }
  Fields& string(std::string_view text) {  // uint32 length, then the bytes
    integer(static_cast<std::uint32_t>(text.size()));
    return bytes({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()});
  }
};

std::vector<std::uint8_t> record(std::uint8_t opcode, const std::vector<std::uint8_t>& content) {
  std::vector<std::uint8_t> r;
  r.reserve(9 + content.size());
  Fields{r}.integer(opcode).integer(static_cast<std::uint64_t>(content.size())).bytes(content);
  return r;
}

}  // namespace

std::uint32_t crc32_update(std::uint32_t crc, std::span<const std::uint8_t> bytes) {
  const std::uint8_t* p = bytes.data();
  std::size_t n = bytes.size();
  while (n >= 8) {
    const std::uint32_t low = crc ^ (static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8U |
                                     static_cast<std::uint32_t>(p[2]) << 16U | static_cast<std::uint32_t>(p[3]) << 24U);
    crc = kTables[7][low & 0xFFU] ^ kTables[6][(low >> 8U) & 0xFFU] ^ kTables[5][(low >> 16U) & 0xFFU] ^ kTables[4][low >> 24U] ^
          kTables[3][p[4]] ^ kTables[2][p[5]] ^ kTables[1][p[6]] ^ kTables[0][p[7]];
    p += 8;
    n -= 8;
  }
  for (; n > 0; --n, ++p) crc = kTables[0][(crc ^ *p) & 0xFFU] ^ (crc >> 8U);
  return crc;
}

std::uint32_t crc32(std::span<const std::uint8_t> bytes) { return ~crc32_update(0xFFFFFFFFU, bytes); }

McapWriter::McapWriter(const std::string& path, ChunkCompression compression, std::size_t chunk_bytes)
    : path_(path), compression_(std::move(compression)), chunk_bytes_(chunk_bytes) {
  if (!compression_.name.empty() && !compression_.compress) throw std::invalid_argument("McapWriter: compression without a compressor");
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw std::runtime_error("cannot create " + path + ": " + std::strerror(errno));
  emit(kMagic);
  std::vector<std::uint8_t> header;
  header.reserve(32);  // (and GCC 12 at -O3 sees no zero-size growth to warn about)
  Fields{header}.string("ros2").string("vimu");
  emit_record(kHeader, header);
}

McapWriter::~McapWriter() {
  if (!closed_ && file_ != nullptr) {
    try {
      close();
    } catch (...) {  // a destructor must not throw; close() reports errors to a caller that asks
    }
  }
  if (file_ != nullptr) std::fclose(file_);
}

void McapWriter::emit(std::span<const std::uint8_t> bytes) {
  if (bytes.empty()) return;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno) + " (disk full?)");
  }
  if (in_data_section_) data_crc_ = crc32_update(data_crc_, bytes);
  offset_ += bytes.size();
}

void McapWriter::emit_record(std::uint8_t opcode, const std::vector<std::uint8_t>& content) { emit(record(opcode, content)); }

std::uint16_t McapWriter::add_schema(std::string_view name, std::string_view encoding, std::string_view text) {
  flush_chunk();
  const auto id = static_cast<std::uint16_t>(schema_records_.size() + 1);  // 0 means "no schema"
  std::vector<std::uint8_t> content;
  Fields{content}.integer(id).string(name).string(encoding).string(text);
  emit_record(kSchema, content);
  schema_records_.push_back(content);
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  flush_chunk();
  const auto id = static_cast<std::uint16_t>(channel_records_.size() + 1);  // 0 means "no channel" to readers
  std::vector<std::uint8_t> map;
  for (const auto& [key, value] : metadata) Fields{map}.string(key).string(value);
  std::vector<std::uint8_t> content;
  Fields{content}
      .integer(id)
      .integer(schema_id)
      .string(topic)
      .string(message_encoding)
      .integer(static_cast<std::uint32_t>(map.size()))
      .bytes(map);
  emit_record(kChannel, content);
  channel_records_.push_back(content);
  return id;
}

void McapWriter::write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                       std::span<const std::uint8_t> data) {
  if (closed_) throw std::logic_error("McapWriter::write after close");
  if (channel_id == 0 || channel_id > channel_records_.size()) throw std::logic_error("McapWriter::write: unknown channel");
  if (chunk_.empty()) chunk_start_time_ = chunk_end_time_ = log_time_ns;
  chunk_start_time_ = std::min(chunk_start_time_, log_time_ns);
  chunk_end_time_ = std::max(chunk_end_time_, log_time_ns);
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  Fields f{chunk_};
  f.integer(kMessage).integer(static_cast<std::uint64_t>(2 + 4 + 8 + 8 + data.size()));
  f.integer(channel_id).integer(sequences_[channel_id]++).integer(log_time_ns).integer(publish_time_ns).bytes(data);
  first_time_ = message_count_ == 0 ? log_time_ns : std::min(first_time_, log_time_ns);
  last_time_ = message_count_ == 0 ? log_time_ns : std::max(last_time_, log_time_ns);
  ++message_count_;
  ++channel_counts_[channel_id];
  if (chunk_.size() >= chunk_bytes_) flush_chunk();
}

void McapWriter::flush_chunk() {
  if (chunk_.empty()) return;
  ChunkIndex index;
  index.start_time = chunk_start_time_;
  index.end_time = chunk_end_time_;
  index.offset = offset_;
  index.records_size = chunk_.size();
  std::vector<std::uint8_t> compressed;
  if (!compression_.name.empty()) compressed = compression_.compress(chunk_);
  const std::vector<std::uint8_t>& records = compression_.name.empty() ? chunk_ : compressed;
  index.compressed_size = records.size();
  std::vector<std::uint8_t> head;
  Fields{head}
      .integer(kChunk)
      .integer(static_cast<std::uint64_t>(8 + 8 + 8 + 4 + 4 + compression_.name.size() + 8 + records.size()))
      .integer(chunk_start_time_)
      .integer(chunk_end_time_)
      .integer(static_cast<std::uint64_t>(chunk_.size()))
      .integer(crc32(chunk_))  // of the uncompressed records
      .string(compression_.name)
      .integer(static_cast<std::uint64_t>(records.size()));
  emit(head);
  emit(records);
  index.length = head.size() + records.size();
  const std::uint64_t indexes_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    std::vector<std::uint8_t> content;
    Fields f{content};
    f.integer(channel).integer(static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [time, at] : entries) f.integer(time).integer(at);
    index.index_offsets[channel] = offset_;
    emit_record(kMessageIndex, content);
  }
  index.index_length = offset_ - indexes_start;
  chunks_.push_back(index);
  chunk_.clear();
  chunk_index_.clear();
  if (std::fflush(file_) != 0) throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno) + " (disk full?)");
}

void McapWriter::close() {
  if (closed_) return;
  flush_chunk();
  std::vector<std::uint8_t> end;
  Fields{end}.integer(~data_crc_);
  emit_record(kDataEnd, end);
  in_data_section_ = false;
  // The summary: its records grouped by opcode, each group's place in the summary offsets.
  const std::uint64_t summary_start = offset_;
  std::uint32_t summary_crc = 0xFFFFFFFFU;
  std::vector<std::array<std::uint64_t, 3>> groups;  // opcode, start, length
  auto group = [&](std::uint8_t opcode, const std::vector<std::vector<std::uint8_t>>& contents) {
    if (contents.empty()) return;
    const std::uint64_t start = offset_;
    for (const auto& content : contents) {
      const std::vector<std::uint8_t> r = record(opcode, content);
      summary_crc = crc32_update(summary_crc, r);
      emit(r);
    }
    groups.push_back({opcode, start, offset_ - start});
  };
  group(kSchema, schema_records_);
  group(kChannel, channel_records_);
  std::vector<std::uint8_t> stats, counts;
  for (const auto& [channel, count] : channel_counts_) Fields{counts}.integer(channel).integer(count);
  Fields{stats}
      .integer(message_count_)
      .integer(static_cast<std::uint16_t>(schema_records_.size()))
      .integer(static_cast<std::uint32_t>(channel_records_.size()))
      .integer(std::uint32_t{0})  // attachments
      .integer(std::uint32_t{0})  // metadata
      .integer(static_cast<std::uint32_t>(chunks_.size()))
      .integer(first_time_)
      .integer(last_time_)
      .integer(static_cast<std::uint32_t>(counts.size()))
      .bytes(counts);
  group(kStatistics, {stats});
  std::vector<std::vector<std::uint8_t>> chunk_indexes;
  for (const ChunkIndex& c : chunks_) {
    std::vector<std::uint8_t> offsets, content;
    for (const auto& [channel, at] : c.index_offsets) Fields{offsets}.integer(channel).integer(at);
    Fields{content}
        .integer(c.start_time)
        .integer(c.end_time)
        .integer(c.offset)
        .integer(c.length)
        .integer(static_cast<std::uint32_t>(offsets.size()))
        .bytes(offsets)
        .integer(c.index_length)
        .string(compression_.name)
        .integer(c.compressed_size)
        .integer(c.records_size);
    chunk_indexes.push_back(content);
  }
  group(kChunkIndex, chunk_indexes);
  const std::uint64_t summary_offset_start = offset_;
  for (const auto& [opcode, start, length] : groups) {
    std::vector<std::uint8_t> content;
    Fields{content}.integer(static_cast<std::uint8_t>(opcode)).integer(start).integer(length);
    const std::vector<std::uint8_t> r = record(kSummaryOffset, content);
    summary_crc = crc32_update(summary_crc, r);
    emit(r);
  }
  std::vector<std::uint8_t> footer;
  Fields{footer}.integer(kFooter).integer(std::uint64_t{20}).integer(summary_start).integer(summary_offset_start);
  summary_crc = ~crc32_update(summary_crc, footer);
  Fields{footer}.integer(summary_crc);
  emit(footer);
  emit(kMagic);
  closed_ = true;
  if (std::fflush(file_) != 0 || std::ferror(file_) != 0) {
    throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno) + " (disk full?)");
  }
}

}  // namespace vimu::host::logging
