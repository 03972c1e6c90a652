#pragma once
// A log file that survives kill -9: whole records (lines) are buffered in memory and
// written with one write() each cadence, then fsync'ed; so after a crash the file ends at a
// record boundary and at most one cadence of data is lost. After a failed write (a full disk,
// a file-size limit) the file is cut back to its last whole record. Write errors throw with the file name and the
// reason (a full disk is an error, never silent loss).
#include <cstdint>
#include <string>
#include <string_view>

namespace vimu::host::logging {

class DurableLog {
 public:
  // Creates (truncates) `path`; throws naming it. Without `fsync_each_sync` a sync writes but
  // leaves the data to the page cache (a file that needs whole records, not kill -9 safety).
  DurableLog(const std::string& path, std::int64_t sync_interval_ns, bool fsync_each_sync = true);
  ~DurableLog();
  DurableLog(const DurableLog&) = delete;
  DurableLog& operator=(const DurableLog&) = delete;

  void append(std::string_view record);  // one or more whole lines
  // Writes and fsyncs when the cadence is due (or `force`); throws on a write error.
  void sync(std::int64_t now_ns, bool force = false);
  void close();  // final sync; throws on a write error
  const std::string& path() const { return path_; }
  std::uint64_t bytes_written() const { return bytes_written_; }
  std::size_t bytes_buffered() const { return buffer_.size(); }
  std::uint64_t syncs() const { return syncs_; }

 private:
  void cut_torn_line(std::size_t done);  // after `done` bytes of the buffer were written

  std::string path_;
  int fd_ = -1;
  std::int64_t interval_ns_;
  bool fsync_;
  std::int64_t last_sync_ns_ = 0;
  std::string buffer_;
  std::uint64_t bytes_written_ = 0, syncs_ = 0;
};

}  // namespace vimu::host::logging
