// vimu::host_io alone (this program links only it): the record reader against the values
// written into its input, the CAN log reader with the caller's parser, the file guards.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "vimu/host/io/line_file.hpp"
#include "vimu/host/io/node_list.hpp"
#include "vimu/host/io/path_guard.hpp"
#include "vimu/host/io/record_reader.hpp"
#include "vimu/host/io/session_folder.hpp"

#include "temp_dir.hpp"

namespace {

namespace io = vimu::host::io;
namespace fs = std::filesystem;

struct TempDir : vimu::test::TempDir {
  TempDir() : vimu::test::TempDir("vimu-host-io") {}
};

struct Read {
  io::SeriesInfo info;
  std::vector<std::vector<double>> values_si;  // per sample, offset + integer * scale
  std::vector<std::int64_t> times_ns;
};

Read read(const std::string& path, const io::ReadOptions& options) {
  Read out;
  out.info = io::read_series(
      path, options,
      [&](const io::SeriesInfo& info, std::int64_t time_ns, const std::vector<std::int64_t>& values) {
        std::vector<double> si;
        for (std::size_t c = 0; c < values.size(); ++c) {
          si.push_back(info.channels[c].offset + static_cast<double>(values[c]) * info.channels[c].scale);
        }
        out.values_si.push_back(si);
        out.times_ns.push_back(time_ns);
      },
      [] {}, [](double) {});
  return out;
}

// The value of channel c at row i, as written into the test files.
double written(std::size_t i, std::size_t c) { return 0.001 * static_cast<double>((i * 7 + c * 3) % 11) + (c < 3 ? 0.0 : 9.8); }

TEST(HostIo, EurocRecordGivesBackTheValuesWrittenAtItsRate) {
  TempDir dir;
  std::string text = "#timestamp [ns],w_x,w_y,w_z,a_x,a_y,a_z\n";
  for (std::size_t i = 0; i < 400; ++i) {
    text += std::to_string(1000000000 + 5000000 * static_cast<long long>(i));
    for (std::size_t c = 0; c < 6; ++c) {
      char value[32];
      std::snprintf(value, sizeof value, ",%.3f", written(i, c));
      text += value;
    }
    text += "\n";
  }
  io::ReadOptions options;
  options.format = "euroc";
  const Read r = read(dir.file("imu0.csv", text), options);
  ASSERT_EQ(r.info.channels.size(), 6U);
  EXPECT_EQ(r.info.samples, 400U);
  EXPECT_NEAR(r.info.rate_hz, 200.0, 1e-9);
  ASSERT_EQ(r.values_si.size(), 400U);
  for (std::size_t i = 0; i < 400; ++i) {
    EXPECT_EQ(r.times_ns[i], 1000000000 + 5000000 * static_cast<long long>(i));
    for (std::size_t c = 0; c < 6; ++c) EXPECT_NEAR(r.values_si[i][c], written(i, c), 1e-12) << i << " " << c;
  }
}

TEST(HostIo, CanLogLinesGoThroughTheCallersParserWithItsVerdicts) {
  TempDir dir;
  const std::string path = dir.file("frames.log", "ok\n# a comment\nremote\nbad line\n");
  io::ReadOptions options;
  options.format = "candump";
  std::vector<std::string> seen;
  options.can_log.parse = [&](std::string_view line, io::CanLogLine& out) -> std::string {
    seen.emplace_back(line);
    out.kind = line == "remote" ? io::CanLogLine::Kind::Remote : io::CanLogLine::Kind::Blank;
    return line == "bad line" ? "the parser's reason" : "";
  };
  try {
    read(path, options);
    FAIL() << "a malformed line was accepted";
  } catch (const io::InputError& error) {
    EXPECT_EQ(std::string(error.what()), path + ":4: the parser's reason");
  }
  EXPECT_EQ(seen, (std::vector<std::string>{"ok", "# a comment", "remote", "bad line"}));
}

TEST(HostIo, ACanLogWithoutAParserIsRefusedNotReadAsEmpty) {
  TempDir dir;
  io::ReadOptions options;
  options.format = "candump";
  EXPECT_THROW(read(dir.file("frames.log", "(1.000000) vcan0 123#00\n"), options), io::InputError);
}

TEST(HostIo, AnOutputThatIsAnInputThroughALinkIsRefused) {
  TempDir dir;
  const std::string input = dir.file("in.csv", "1\n");
  fs::create_hard_link(input, dir.path / "other-name.csv");
  const std::string other = (dir.path / "other-name.csv").string();
  EXPECT_TRUE(io::same_file(input, other));
  EXPECT_FALSE(io::same_file(input, dir.file("out.csv", "2\n")));
  EXPECT_THROW(io::refuse_outputs_over_inputs({{"the input", input}}, {{"--json", other}}), std::runtime_error);
  EXPECT_NO_THROW(io::refuse_outputs_over_inputs({{"the input", input}}, {{"--json", "-"}, {"--csv", ""}}));
}

TEST(HostIo, SessionFilesAreTheHostsOwnNamesOnly) {
  for (const char* name : {"frames.log", "imu0.csv", "imu12.yaml", "allan0.png", "trajectory0.tum", "truth3.tum", "noise0.json"}) {
    EXPECT_TRUE(io::is_session_file(name)) << name;
  }
  for (const char* name : {"imu.csv", "imu0", "imu0.", "imu0.CSV", "imu0.csv~", "frames.log.bak", "myimu0.csv", "status.jsonl", "imu0x.csv",
                           "truth.tum", ""}) {
    EXPECT_FALSE(io::is_session_file(name)) << name;
  }
}

// A file-size limit (ulimit -f) stops a LineFile with the file's name, and the file ends at
// its last whole line: a reader never meets a torn row.
TEST(HostIo, ALineFileCutShortKeepsWholeLinesOnly) {
  TempDir dir;
  const std::string path = (dir.path / "rows.csv").string();
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto old_handler = ::signal(SIGXFSZ, SIG_IGN);  // EFBIG instead of the signal
  rlimit limited = old;
  limited.rlim_cur = 100000;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &limited), 0);
  std::string error;
  try {
    io::LineFile file(path);
    for (int row = 0; row < 100000; ++row) file.write("1403636579758555392,0.1234567,0.2345678,0.3456789\n");
    file.close();
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &old);
  ::signal(SIGXFSZ, old_handler);
  EXPECT_EQ(error.rfind("cannot write " + path + ": ", 0), 0U) << error;
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(text.empty());
  EXPECT_LE(text.size(), 100000U);
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(text.size() % 50, 0U);  // whole rows of 50 bytes
}

TEST(HostIo, NodeListsAreDecimalNumbersAndRangesOnly) {
  EXPECT_EQ(io::parse_node_list("0-15"), 0xFFFF);
  EXPECT_EQ(io::parse_node_list("0,2,5-7"), 0b11100101);
  EXPECT_EQ(io::parse_node_list("010"), 1U << 10);  // decimal, not octal
  for (const char* bad : {"0x5", "3abc", "1.5", "5-3", "", "1,,2", "16"}) {
    EXPECT_THROW(io::parse_node_list(bad), std::invalid_argument) << bad;
  }
}

}  // namespace
