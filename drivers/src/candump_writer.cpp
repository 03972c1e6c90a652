#include "vimu/drivers/candump_writer.hpp"

#include <stdio_ext.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include "vimu/drivers/candump_log.hpp"
#include "vimu/drivers/text_file.hpp"

namespace vimu::drivers {

std::int64_t monotonic_ns() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1000000000 + now.tv_nsec;
}

std::int64_t realtime_ns() {
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1000000000 + now.tv_nsec;
}

namespace candump {

LogWriter::LogWriter(const std::string& path, std::string interface_name) : path_(path), interface_(std::move(interface_name)) {
  if (path == "-") {
    file_ = stdout;
  } else {
    file_ = std::fopen(path.c_str(), "w");
    if (file_ == nullptr) throw std::runtime_error("cannot create " + path + ": " + std::strerror(errno));
    owns_file_ = true;
  }
}

LogWriter::~LogWriter() {
  if (owns_file_ && file_ != nullptr) std::fclose(file_);
}

void LogWriter::fail(const char* what) {
  const int error = errno;
  // What stdio still holds is dropped, and the file cut back to its last whole line: a reader
  // of the log never meets a torn frame.
  if (file_ != nullptr) {
    __fpurge(file_);
    cut_to_last_record(::fileno(file_));
  }
  throw std::runtime_error(std::string(what) + " " + path_ + ": " + std::strerror(error));
}

SendResult LogWriter::send(const protocol::CanFrame& frame, std::int64_t timestamp_ns, std::int64_t) {
  std::string line = format_line(timestamp_ns, interface_, frame);
  line += '\n';
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size()) fail("cannot write");
  ++counters_.frames_sent;
  counters_.bytes_sent += frame.length;
  return SendResult::Sent;
}

bool LogWriter::flush(std::int64_t) {
  if (std::fflush(file_) != 0) fail("cannot write");
  return true;
}

void LogWriter::close() {
  if (file_ == nullptr) return;
  if (std::fflush(file_) != 0) fail("cannot write");  // the destructor closes it
  const bool closed = !owns_file_ || std::fclose(file_) == 0;
  file_ = nullptr;
  if (!closed) fail("cannot write");
}

}  // namespace candump
}  // namespace vimu::drivers
