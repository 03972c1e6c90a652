#include "vimu/host/logging/durable_log.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace vimu::host::logging {

DurableLog::DurableLog(const std::string& path, std::int64_t sync_interval_ns, bool fsync_each_sync)
    : path_(path), interval_ns_(sync_interval_ns), fsync_(fsync_each_sync) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot create " + path + ": " + std::strerror(errno));
  buffer_.reserve(1 << 20);
}

DurableLog::~DurableLog() {
  if (fd_ >= 0) {
    try {
      close();
    } catch (const std::exception&) {
      // The destructor cannot report; close() is called explicitly on the normal path.
    }
  }
}

void DurableLog::append(std::string_view record) { buffer_.append(record); }

void DurableLog::sync(std::int64_t now_ns, bool force) {
  if (fd_ < 0) return;
  if (!force && now_ns - last_sync_ns_ < interval_ns_) return;
  last_sync_ns_ = now_ns;
  std::size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t written = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (written < 0 && errno == EINTR) continue;
    if (written <= 0) {
      const int error = written < 0 ? errno : 0;
      cut_torn_line(done);
      throw std::runtime_error("cannot write " + path_ + ": " + (error != 0 ? std::strerror(error) : "no progress"));
    }
    done += static_cast<std::size_t>(written);
  }
  bytes_written_ += done;
  buffer_.clear();
  // /dev/full and pipes reject fsync with EINVAL/EROFS-like errors: only real failures count.
  if (fsync_ && ::fsync(fd_) != 0 && errno != EINVAL && errno != EROFS) {
    throw std::runtime_error("cannot sync " + path_ + ": " + std::strerror(errno));
  }
  ++syncs_;
}

void DurableLog::cut_torn_line(std::size_t done) {
  // The buffer holds whole lines: keep those written whole, cut the torn one off (a regular
  // file only; a pipe or a device cannot be cut, and needs not be).
  const std::size_t last_newline = done == 0 ? std::string::npos : buffer_.rfind('\n', done - 1);
  const std::size_t whole = last_newline == std::string::npos ? 0 : last_newline + 1;
  struct stat file {};
  if (whole < done && ::fstat(fd_, &file) == 0 && S_ISREG(file.st_mode)) {
    if (::ftruncate(fd_, static_cast<off_t>(bytes_written_ + whole)) == 0) done = whole;
  }
  bytes_written_ += done;
  buffer_.erase(0, done);
}

void DurableLog::close() {
  if (fd_ < 0) return;
  sync(0, true);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw std::runtime_error("cannot close " + path_ + ": " + std::strerror(errno));
}

}  // namespace vimu::host::logging
