#include "vimu/drivers/text_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace vimu::drivers {
namespace {

[[noreturn]] void fail(const std::string& path, int error) {
  throw std::runtime_error("cannot write " + path + ": " + std::strerror(error));
}

// Returns 0 or the errno of the first failure.
int write_all(int fd, std::string_view text) {
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return n < 0 ? errno : ENOSPC;
    done += static_cast<std::size_t>(n);
  }
  return 0;
}

// Offset just past the last `delimiter` in the first `size` bytes of `reader`, or -1 on a read error.
off_t end_of_last_record(int reader, off_t size, char delimiter) {
  char block[4096];
  for (off_t end = size; end > 0;) {
    const off_t start = end > static_cast<off_t>(sizeof block) ? end - static_cast<off_t>(sizeof block) : 0;
    const ssize_t n = ::pread(reader, block, static_cast<std::size_t>(end - start), start);
    if (n < 0 && errno == EINTR) continue;
    if (n != end - start) return -1;
    for (ssize_t i = n; i > 0; --i) {
      if (block[i - 1] == delimiter) return start + i;
    }
    end = start;
  }
  return 0;
}

}  // namespace

bool cut_to_last_record(int fd, char delimiter) {
  struct stat file {};
  if (::fstat(fd, &file) != 0) return false;
  if (!S_ISREG(file.st_mode) || file.st_size == 0) return true;
  const int reader = ::open(("/proc/self/fd/" + std::to_string(fd)).c_str(), O_RDONLY | O_CLOEXEC);
  if (reader < 0) return false;
  const off_t end = end_of_last_record(reader, file.st_size, delimiter);
  const int read_error = errno;
  ::close(reader);
  if (end < 0) {
    errno = read_error;
    return false;
  }
  return end == file.st_size || ::ftruncate(fd, end) == 0;
}

bool cut_to_last_record(const std::string& path, char delimiter) {
  // Non-blocking: a FIFO without a reader must not hang the error path (it fails with ENXIO).
  const int fd = ::open(path.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return errno == ENOENT || errno == ENXIO;
  const bool cut = cut_to_last_record(fd, delimiter);
  const int error = errno;
  ::close(fd);
  errno = error;
  return cut;
}

void write_text_file(const std::string& path, std::string_view text) {
  if (path == "-") {
    if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size() || std::fflush(stdout) != 0) fail("standard output", errno);
    return;
  }
  struct stat existing {};
  if (::stat(path.c_str(), &existing) == 0 && !S_ISREG(existing.st_mode)) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
    if (fd < 0) fail(path, errno);
    const int error = write_all(fd, text);
    if (::close(fd) != 0 && error == 0) fail(path, errno);
    if (error != 0) fail(path, error);
    return;
  }
  const std::string temporary = path + ".vimu-tmp-" + std::to_string(::getpid());
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) fail(path, errno);
  int error = write_all(fd, text);
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error == 0 && ::rename(temporary.c_str(), path.c_str()) != 0) error = errno;
  if (error != 0) {
    ::unlink(temporary.c_str());
    fail(path, error);
  }
}

}  // namespace vimu::drivers
