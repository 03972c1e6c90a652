// A serial link that hangs up and comes back, cut at every byte of a packet: the frames
// received are exactly the ones sent whole, on either side of the cut (the torn packet must
// not swallow the first packet of the next connection), and the receiver's sample counter
// counts exactly the samples not received as lost. A FIFO stands in for the device: its
// writer closing is the hang-up, and the reader reopens the same path.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "vimu/drivers/frame_source.hpp"
#include "vimu/host/bus_decoder.hpp"
#include "vimu/protocol/fd.hpp"
#include "vimu/protocol/serial.hpp"

namespace vimu::drivers {
namespace {

constexpr std::size_t kSamples = 24, kCutPacket = 10, kGap = 2;

std::vector<std::vector<std::uint8_t>> sample_packets(std::vector<protocol::CanFrame>& frames) {
  std::vector<std::vector<std::uint8_t>> packets;
  for (std::uint32_t k = 0; k < kSamples; ++k) {
    protocol::SampleRecord sample;
    sample.counter = k;
    sample.sensor_time_ns = 5'000'000ULL * k;
    sample.gyro_fs_q31 = {static_cast<std::int32_t>(k * 1000U), 0, -1};
    protocol::CanFrame frame;
    protocol::fd::encode_sample(sample, protocol::kDefaultBusBaseId, 0, frame);
    std::vector<std::uint8_t> wire(protocol::serial::kMaxWireBytes);
    wire.resize(protocol::serial::encode_packet(frame, wire.data(), wire.size()));
    packets.push_back(wire);
    frames.push_back(frame);
  }
  return packets;
}

void write_all(int fd, const std::vector<std::uint8_t>& bytes) {
  for (std::size_t done = 0; done < bytes.size();) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n <= 0) return;
    done += static_cast<std::size_t>(n);
  }
}

// The two connections' bytes: packets before the cut and `cut` bytes of the cut packet; then
// the packets after the gap.
void feed(const std::string& path, const std::vector<std::vector<std::uint8_t>>& packets, std::size_t cut,
          const std::atomic<std::uint64_t>& hangups, const std::atomic<bool>& done) {
  std::vector<std::uint8_t> first, second;
  for (std::size_t k = 0; k < kCutPacket; ++k) first.insert(first.end(), packets[k].begin(), packets[k].end());
  first.insert(first.end(), packets[kCutPacket].begin(), packets[kCutPacket].begin() + static_cast<std::ptrdiff_t>(cut));
  for (std::size_t k = kCutPacket + 1 + kGap; k < kSamples; ++k) second.insert(second.end(), packets[k].begin(), packets[k].end());
  for (const auto* bytes : {&first, &second}) {
    // A FIFO reader sees the hang-up only if no writer is back first: wait for it.
    while (bytes == &second && hangups == 0 && !done) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const int fd = ::open(path.c_str(), O_WRONLY);  // waits for the reader to (re)open
    write_all(fd, *bytes);
    ::close(fd);
  }
  // Lets a reader that reconnects once more go on, until it has finished.
  while (!done) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_NONBLOCK);
    if (fd >= 0) ::close(fd);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

TEST(SerialSource, AHangUpAtEveryByteOfAPacketLosesOnlyTheFramesNotSentWhole) {
  std::vector<protocol::CanFrame> sent;
  const auto packets = sample_packets(sent);
  std::vector<protocol::CanFrame> expected(sent.begin(), sent.begin() + kCutPacket);
  expected.insert(expected.end(), sent.begin() + kCutPacket + 1 + kGap, sent.end());
  const std::string path = testing::TempDir() + "vimu-serial-reconnect-" + std::to_string(::getpid());
  for (std::size_t cut = 0; cut < packets[kCutPacket].size(); ++cut) {
    ::unlink(path.c_str());
    ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
    std::atomic<bool> done{false};
    std::atomic<std::uint64_t> hangups{0};
    std::thread writer(feed, path, packets, cut, std::cref(hangups), std::cref(done));
    std::vector<protocol::CanFrame> received;
    {
      auto source = open_frame_source(LinkSpec{LinkKind::Serial, path, 0});
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
      while (source->counters().hangups < 2 && std::chrono::steady_clock::now() < deadline) {
        source->poll(50, [&](const protocol::CanFrame& frame, std::int64_t) { received.push_back(frame); });
        hangups = source->counters().hangups;
      }
      done = true;
    }
    writer.join();
    ASSERT_EQ(received.size(), expected.size()) << "cut after byte " << cut;
    host::BusDecoder::Options options;
    options.fallback_info = protocol::DeviceInfo{};
    options.fallback_info->output_rate_hz = 200;
    host::BusDecoder decoder(options, [](const host::DecodedSample&) {});
    for (const auto& frame : received) decoder.push(frame, 0);
    decoder.finish();
    const auto& counters = decoder.fd_counters(0);
    EXPECT_EQ(counters.samples_complete, expected.size()) << "cut after byte " << cut;
    EXPECT_EQ(counters.samples_lost + counters.samples_incomplete, kGap + 1U) << "cut after byte " << cut;
    for (std::size_t i = 0; i < expected.size(); ++i) {
      EXPECT_EQ(received[i].id, expected[i].id) << cut;
      EXPECT_EQ(received[i].data, expected[i].data) << "cut after byte " << cut << ", frame " << i;
    }
  }
  ::unlink(path.c_str());
}

}  // namespace
}  // namespace vimu::drivers
