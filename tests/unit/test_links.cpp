// Link helpers that need no hardware: the tick clock's due times, the lateness histogram
// against a sorted brute force, the candump writer against the parser, the serial speed
// table, the fault parser's errors, and the SocketCAN error path on a kernel without CAN.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "vimu/drivers/candump_log.hpp"
#include "vimu/drivers/candump_writer.hpp"
#include "vimu/drivers/realtime.hpp"
#include "vimu/drivers/serial/serial_link.hpp"
#include "vimu/drivers/socketcan/socketcan_link.hpp"

namespace vimu::drivers {
namespace {

TEST(TickClock, DueTimesAreExactMultiplesOfThePeriod) {
  const realtime::TickClock clock(200, 1000);
  EXPECT_EQ(clock.due_ns(0), 1000);
  EXPECT_EQ(clock.due_ns(1), 1000 + 5000000);
  EXPECT_EQ(clock.due_ns(200ULL * 86400 * 365), 1000 + 86400LL * 365 * 1000000000);  // a year: no drift
  const realtime::TickClock odd(3, 0);                                               // 333,333,333.3 ns: rounding never accumulates
  EXPECT_EQ(odd.due_ns(3), 1000000000);
  EXPECT_EQ(odd.due_ns(3000000), 1000000LL * 1000000000);
}

TEST(LatenessHistogram, QuantilesMatchASortedBruteForceToOneMicrosecond) {
  std::mt19937_64 random(5);
  std::exponential_distribution<double> lateness(1.0 / 40000);  // mean 40 us
  realtime::LatenessHistogram histogram;
  std::vector<std::int64_t> all;
  for (int i = 0; i < 100000; ++i) {
    const auto value = static_cast<std::int64_t>(lateness(random));
    histogram.add(value);
    all.push_back(value);
  }
  histogram.add(50'000'000);  // beyond the bins: goes to overflow, max exact
  all.push_back(50'000'000);
  std::sort(all.begin(), all.end());
  for (double q : {0.5, 0.9, 0.99, 0.999}) {
    const auto rank = static_cast<std::size_t>(std::max(1.0, q * static_cast<double>(all.size()) + 0.5));
    const std::int64_t exact = all[rank - 1];
    EXPECT_GE(histogram.quantile_ns(q), exact) << q;
    EXPECT_LE(histogram.quantile_ns(q), exact + 1000) << q;
  }
  EXPECT_EQ(histogram.max_ns(), 50'000'000);
  EXPECT_EQ(histogram.count(), all.size());
  EXPECT_EQ(histogram.above_ns(20'000'000), 1U);
}

TEST(CandumpWriter, LinesParseBackToTheSameFrames) {
  const std::string path = ::testing::TempDir() + "/writer.log";
  std::vector<protocol::CanFrame> frames;
  {
    candump::LogWriter writer(path, "vcan0");
    for (std::uint8_t i = 0; i < 20; ++i) {
      protocol::CanFrame frame;
      frame.id = 0x100U + i;
      frame.format = i % 2 == 0 ? protocol::FrameFormat::Classic : protocol::FrameFormat::Fd;
      frame.length = static_cast<std::uint8_t>(i % 2 == 0 ? i % 9 : 48);
      frame.fd_flags = static_cast<std::uint8_t>(i % 2 == 0 ? 0 : protocol::kFdFlagBitRateSwitch);
      for (std::size_t b = 0; b < frame.length; ++b) frame.data[b] = static_cast<std::uint8_t>(b * 7 + i);
      frames.push_back(frame);
      EXPECT_EQ(writer.send(frame, 1700000000123456000LL + i * 5000000LL, 0), SendResult::Sent);
    }
    writer.close();
    EXPECT_EQ(writer.counters().frames_sent, 20U);
  }
  std::ifstream in(path);
  std::string line;
  std::size_t index = 0;
  while (std::getline(in, line)) {
    candump::LogLine parsed;
    ASSERT_EQ(candump::parse_line(line, parsed), candump::ParseError::None) << line;
    ASSERT_LT(index, frames.size());
    const auto& expected = frames[index];
    EXPECT_EQ(parsed.frame.id, expected.id);
    EXPECT_EQ(parsed.frame.format, expected.format);
    EXPECT_EQ(parsed.frame.length, expected.length);
    EXPECT_TRUE(std::equal(expected.data.begin(), expected.data.begin() + expected.length, parsed.frame.data.begin()));
    EXPECT_EQ(parsed.timestamp_ns, 1700000000123456000LL + static_cast<std::int64_t>(index) * 5000000LL);
    EXPECT_EQ(parsed.interface, "vcan0");
    ++index;
  }
  EXPECT_EQ(index, frames.size());
}

TEST(CandumpWriter, AFullDiskIsAnErrorNamingTheFile) {
  if (access("/dev/full", W_OK) != 0) GTEST_SKIP() << "no /dev/full";
  candump::LogWriter writer("/dev/full", "vcan0");
  protocol::CanFrame frame;
  frame.length = 8;
  try {
    for (int i = 0; i < 100000; ++i) writer.send(frame, 0, 0);  // fills the stdio buffer, then fails
    writer.close();
    FAIL() << "no error on /dev/full";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("/dev/full"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("No space left"), std::string::npos) << error.what();
  }
}

TEST(Serial, SpeedTableKnowsCommonRatesOnly) {
  EXPECT_NE(serial::speed_constant(115200), 0U);
  EXPECT_NE(serial::speed_constant(921600), 0U);
  EXPECT_EQ(serial::speed_constant(123456), 0U);
}

// A reader whose set-up throws after open() (here an unsupported baud rate on a
// pty) must close its descriptor; the host retries in a loop and used to leak one per try.
TEST(Serial, AFailedSetUpLeaksNoDescriptor) {
  auto open_descriptors = [] {
    std::size_t count = 0;
    for (int fd = 0; fd < 4096; ++fd) count += ::fcntl(fd, F_GETFD) != -1 ? 1U : 0U;
    return count;
  };
  drivers::serial::SerialLink pty = drivers::serial::SerialLink::open_pty();
  const std::size_t before = open_descriptors();
  std::size_t refused = 0;
  for (int attempt = 0; attempt < 50; ++attempt) {
    try {
      drivers::serial::SerialReader reader(pty.slave_path(), 12345);
    } catch (const std::runtime_error&) {
      ++refused;
    }
  }
  EXPECT_EQ(refused, 50U);
  EXPECT_EQ(open_descriptors(), before);
}

protocol::CanFrame fd_frame(std::uint8_t fill) {
  protocol::CanFrame frame;
  frame.id = 0x104;
  frame.format = protocol::FrameFormat::Fd;
  frame.length = 64;
  frame.data.fill(fill);
  return frame;
}

// A pty whose reader has gone: poll() on the master returns at once with POLLHUP, and the
// send loop used to spin on it until each frame's deadline (5 s per frame in --fast, one core
// busy). Now every such frame is dropped at once and counted as a send on a down link; a new
// reader is counted as a reopening and gets the next frame.
TEST(Serial, APtyWithoutItsReaderDropsAtOnceAndCountsTheLinkDown) {
  drivers::serial::SerialLink pty = drivers::serial::SerialLink::open_pty();
  std::vector<std::uint8_t> bytes(1 << 16);
  {
    drivers::serial::SerialReader reader(pty.slave_path());
    ASSERT_EQ(pty.send(fd_frame(1), 0, monotonic_ns() + 1000000000), SendResult::Sent);
    EXPECT_GT(reader.read(bytes.data(), bytes.size(), 1000), 0);
  }
  const std::size_t frames = 2000;  // ~150 KB: more than the write buffer
  for (std::size_t i = 0; i < frames; ++i) pty.send(fd_frame(2), 0, monotonic_ns() + 50000000);
  const LinkCounters& counters = pty.counters();
  EXPECT_GT(counters.frames_dropped, 0U);
  EXPECT_EQ(counters.interface_down, counters.frames_dropped);
  EXPECT_EQ(counters.busy_retries, 0U);
  EXPECT_FALSE(pty.flush(monotonic_ns() + 1000000000));  // nobody will read what is buffered
  EXPECT_EQ(counters.reopened, 0U);

  // A new reader, reading beside (what was buffered while nobody read comes first).
  drivers::serial::SerialReader again(pty.slave_path());
  std::atomic<bool> stop{false};
  std::atomic<long> received{0};
  std::thread reading([&] {
    std::vector<std::uint8_t> chunk(1 << 16);
    while (!stop.load()) {
      const long n = again.read(chunk.data(), chunk.size(), 10);
      if (n > 0) received += n;
    }
  });
  EXPECT_EQ(pty.send(fd_frame(3), 0, monotonic_ns() + 2000000000), SendResult::Sent);
  EXPECT_TRUE(pty.flush(monotonic_ns() + 2000000000));
  stop = true;
  reading.join();
  EXPECT_GT(received.load(), 0);
  EXPECT_EQ(counters.reopened, 1U);
}

// At exit a pty whose reader is gone (or never came) cannot drain: flush says so at once
// instead of waiting out its deadline (the emulator took 5 s to exit after SIGTERM). With an
// hour's deadline, the old wait would hang this test until ctest's timeout.
TEST(Serial, FlushWithoutAReaderAnswersAtOnce) {
  const std::int64_t an_hour = 3600LL * 1000000000LL;
  {  // nobody ever read
    drivers::serial::SerialLink pty = drivers::serial::SerialLink::open_pty();
    ASSERT_EQ(pty.send(fd_frame(5), 0, monotonic_ns() + 1000000000), SendResult::Sent);
    EXPECT_FALSE(pty.flush(monotonic_ns() + an_hour)) << "nobody read the frame";
  }
  {  // a reader that reads to the end: drained
    drivers::serial::SerialLink pty = drivers::serial::SerialLink::open_pty();
    drivers::serial::SerialReader reader(pty.slave_path());
    std::atomic<bool> stop{false};
    std::thread reading([&] {
      std::vector<std::uint8_t> chunk(256);
      while (!stop.load()) reader.read(chunk.data(), chunk.size(), 10);
    });
    ASSERT_EQ(pty.send(fd_frame(6), 0, monotonic_ns() + 1000000000), SendResult::Sent);
    EXPECT_TRUE(pty.flush(monotonic_ns() + an_hour));
    stop = true;
    reading.join();
  }
}

std::string link_target(const std::string& link) {
  std::array<char, 4096> buffer{};
  const ssize_t length = ::readlink(link.c_str(), buffer.data(), buffer.size() - 1);
  return length > 0 ? std::string(buffer.data(), static_cast<std::size_t>(length)) : "";
}

// `pty:LINK`: a symbolic link names the slave while the emulator runs and goes with it, so a
// receiver that reopens the name cannot reach another program's pty with the same number.
TEST(Serial, APtyNamedByALinkRemovesItOnCloseAndRefusesToReplaceAFile) {
  char directory_template[] = "/tmp/vimu-pty-link-XXXXXX";
  ASSERT_NE(::mkdtemp(directory_template), nullptr);
  const std::string directory = directory_template;
  const std::string link = directory + "/tty0";
  ASSERT_EQ(::symlink("/dev/pts/stale-from-a-killed-emulator", link.c_str()), 0);  // a stale link is replaced
  {
    drivers::serial::SerialLink pty = drivers::serial::SerialLink::open_pty(link);
    EXPECT_EQ(pty.reader_path(), link);
    EXPECT_EQ(link_target(link), pty.slave_path());
    drivers::serial::SerialReader reader(link);  // what a receiver opens
    ASSERT_EQ(pty.send(fd_frame(4), 0, monotonic_ns() + 1000000000), SendResult::Sent);
    std::vector<std::uint8_t> bytes(256);
    EXPECT_GT(reader.read(bytes.data(), bytes.size(), 1000), 0);
  }
  EXPECT_EQ(link_target(link), "") << "the link outlived its pty";
  EXPECT_NE(::access(link.c_str(), F_OK), 0);

  {  // taken over by another emulator since: left alone
    drivers::serial::SerialLink pty = drivers::serial::SerialLink::open_pty(link);
    ASSERT_EQ(::unlink(link.c_str()), 0);
    ASSERT_EQ(::symlink("/dev/pts/someone-else", link.c_str()), 0);
  }
  EXPECT_EQ(link_target(link), "/dev/pts/someone-else");
  ASSERT_EQ(::unlink(link.c_str()), 0);

  {
    std::ofstream file(link);
    file << "user data\n";
  }
  try {
    drivers::serial::SerialLink pty = drivers::serial::SerialLink::open_pty(link);
    ADD_FAILURE() << "a regular file was replaced";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("exists and is not a symbolic link"), std::string::npos) << error.what();
  }
  std::ifstream kept(link);
  std::string line;
  std::getline(kept, line);
  EXPECT_EQ(line, "user data");
  ::unlink(link.c_str());
  ::rmdir(directory.c_str());
}

TEST(SocketCan, AKernelWithoutCanGivesAClearError) {
  const int probe = ::socket(PF_CAN, SOCK_RAW, 1);
  if (probe >= 0) {
    ::close(probe);
    GTEST_SKIP() << "this kernel has CAN: covered by the real-kernel harness";
  }
  try {
    socketcan::SocketCanLink link(socketcan::Options{});
    FAIL();
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("no SocketCAN"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace vimu::drivers
