#pragma once
// Output files of whole lines (datasets, trajectories, reports) whose every write is checked:
// a full disk or a file-size limit stops the run with the file's name, and the file is cut
// back to its last whole line, so a reader never meets a torn row (logging::DurableLog, without
// its fsync). Text is buffered and written in blocks of 8 KiB.
#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

#include "vimu/host/logging/durable_log.hpp"

namespace vimu::host::io {

class LineFile {
 public:
  LineFile() = default;
  // Creates (truncates) `path`; throws std::runtime_error "cannot create PATH: REASON".
  explicit LineFile(const std::string& path) { open(path); }
  void open(const std::string& path) { log_ = std::make_unique<logging::DurableLog>(path, 0, false); }
  bool is_open() const { return log_ != nullptr; }
  // `text`: whole lines. Throws std::runtime_error "cannot write PATH: REASON".
  void write(std::string_view text) {
    log_->append(text);
    if (log_->bytes_buffered() >= kBlockBytes) log_->sync(0, true);
  }
  void close() {
    if (log_) log_->close();
  }
  const std::string& path() const { return log_->path(); }

 private:
  static constexpr std::size_t kBlockBytes = 8 << 10;  // as a stdio buffer: a reader of a growing file keeps up
  std::unique_ptr<logging::DurableLog> log_;
};

// A whole small file at once (reports, YAML); throws as LineFile does.
inline void write_whole_file(const std::string& path, std::string_view text) {
  LineFile file(path);
  file.write(text);
  file.close();
}

}  // namespace vimu::host::io
