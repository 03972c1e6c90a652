#pragma once
// Consistent Overhead Byte Stuffing (Cheshire & Baker, 1999): a packet of n bytes becomes
// at most n + ceil(n / 254) bytes with no zero byte; 0x00 then delimits packets, so a
// receiver that sees garbage loses at most the packet it is in.
#include <array>
#include <cstddef>
#include <cstdint>

namespace vimu::protocol::cobs {

constexpr std::size_t max_encoded_size(std::size_t payload_size) { return payload_size + payload_size / 254U + 1U; }

// Encodes `size` bytes into `out` (capacity `out_capacity`), without the 0x00 delimiter.
// Returns the encoded size, or 0 if `out` is too small.
std::size_t encode(const std::uint8_t* data, std::size_t size, std::uint8_t* out, std::size_t out_capacity);
// Decodes one encoded packet (no delimiter) into `out`. Returns the decoded size, or -1
// for a malformed packet (a zero byte inside, a code byte pointing past the end, or no room).
std::ptrdiff_t decode(const std::uint8_t* data, std::size_t size, std::uint8_t* out, std::size_t out_capacity);

struct StreamCounters {
  std::uint64_t packets = 0;          // well-formed packets delivered
  std::uint64_t bytes_discarded = 0;  // bytes thrown away while resynchronizing
  std::uint64_t oversize = 0;         // packets longer than the maximum
  std::uint64_t malformed = 0;        // bad COBS structure
  std::uint64_t empty = 0;            // delimiters with nothing between them (ignored)
};

// Streaming decoder with a fixed maximum packet size. Feed bytes one at a time; when a
// delimiter completes a good packet, push() returns true and packet()/packet_size() hold it.
template <std::size_t kMaxPacket>
class StreamDecoder {
 public:
  static constexpr std::size_t kMaxEncoded = max_encoded_size(kMaxPacket);

  bool push(std::uint8_t byte) {
    if (byte != 0) {
      if (overflowed_) {
        ++counters_.bytes_discarded;
      } else if (encoded_size_ == kMaxEncoded) {
        overflowed_ = true;
        counters_.bytes_discarded += encoded_size_ + 1U;
        ++counters_.oversize;
        encoded_size_ = 0;
      } else {
        encoded_[encoded_size_++] = byte;
      }
      return false;
    }
    // Delimiter: end of a packet (or of the garbage before one).
    const bool had_overflow = overflowed_;
    const std::size_t encoded_size = encoded_size_;
    overflowed_ = false;
    encoded_size_ = 0;
    if (had_overflow) return false;
    if (encoded_size == 0) {
      ++counters_.empty;
      return false;
    }
    const std::ptrdiff_t decoded = decode(encoded_.data(), encoded_size, packet_.data(), packet_.size());
    if (decoded <= 0) {
      ++counters_.malformed;
      counters_.bytes_discarded += encoded_size;
      return false;
    }
    packet_size_ = static_cast<std::size_t>(decoded);
    ++counters_.packets;
    return true;
  }
  // Bytes held for a packet not yet delimited (counted as discarded if the stream ends).
  std::size_t pending() const { return encoded_size_; }
  // The link broke: the packet under way can never be completed; its bytes are counted as
  // discarded, so that the next link's first packet is decoded on its own.
  void discard_pending() {
    counters_.bytes_discarded += encoded_size_;
    encoded_size_ = 0;
    overflowed_ = false;
  }
  const std::uint8_t* packet() const { return packet_.data(); }
  std::size_t packet_size() const { return packet_size_; }
  const StreamCounters& counters() const { return counters_; }
  // Packets rejected after COBS decoding (by the caller's checks) are counted here too.
  void count_discarded(std::size_t bytes) { counters_.bytes_discarded += bytes; }

 private:
  std::array<std::uint8_t, kMaxEncoded> encoded_{};
  std::array<std::uint8_t, kMaxPacket> packet_{};
  std::size_t encoded_size_ = 0;
  std::size_t packet_size_ = 0;
  bool overflowed_ = false;
  StreamCounters counters_{};
};

}  // namespace vimu::protocol::cobs
