#include "vimu/host/logging/durable_log.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace vimu::host::logging {

DurableLog::DurableLog(const std::string& path, std::int64_t sync_interval_ns)
    : path_(path), interval_ns_(sync_interval_ns) {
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
    if (written < 0) {
      if (errno == EINTR) continue;
      const int error = errno;
      buffer_.erase(0, done);
      throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(error));
    }
    if (written == 0) {
      buffer_.erase(0, done);
      throw std::runtime_error("cannot write " + path_ + ": no progress");
    }
    done += static_cast<std::size_t>(written);
  }
  bytes_written_ += done;
  buffer_.clear();
  // /dev/full and pipes reject fsync with EINVAL/EROFS-like errors: only real failures count.
  if (::fsync(fd_) != 0 && errno != EINVAL && errno != EROFS) {
    throw std::runtime_error("cannot sync " + path_ + ": " + std::strerror(errno));
  }
  ++syncs_;
}

void DurableLog::close() {
  if (fd_ < 0) return;
  sync(0, true);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw std::runtime_error("cannot close " + path_ + ": " + std::strerror(errno));
}

}  // namespace vimu::host::logging
