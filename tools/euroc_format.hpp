#pragma once
// The EuRoC CSV formats the tools write (host/trajectory/euroc_format.hpp), and a file whose
// every write is checked so that a full disk stops the run with the file's name.
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

#include "vimu/drivers/text_file.hpp"
#include "vimu/host/trajectory/euroc_format.hpp"

namespace vimu::tools {

using host::trajectory::euroc_imu_line;
using host::trajectory::euroc_state_line;
using host::trajectory::GroundTruthRow;
using host::trajectory::kEurocImuHeader;
using host::trajectory::kEurocStateHeader;

class CheckedFile {
 public:
  CheckedFile() = default;
  explicit CheckedFile(std::string path) { open(std::move(path)); }
  void open(std::string path) {
    path_ = std::move(path);
    out_.open(path_);
    if (!out_) throw std::runtime_error("cannot create " + path_);
  }
  bool is_open() const { return out_.is_open(); }
  void write(const std::string& text) {
    out_ << text;
    if (!out_) fail();
  }
  void close() {
    out_.close();
    if (!out_) fail();
  }
  const std::string& path() const { return path_; }

 private:
  // Closed, and cut back to its last whole line: a reader never meets a torn row.
  [[noreturn]] void fail() {
    const int error = errno;
    out_.close();
    drivers::cut_to_last_record(path_);
    throw std::runtime_error("cannot write " + path_ + ": " + (error != 0 ? std::strerror(error) : "disk full?"));
  }

  std::string path_;
  std::ofstream out_;
};

// A whole small file at once (reports, yaml).
inline void write_whole_file(const std::string& path, const std::string& text) {
  CheckedFile file(path);
  file.write(text);
  file.close();
}

}  // namespace vimu::tools
