#include "vimu/host/io/input_file.hpp"

#include <zlib.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace vimu::host::io {

// zlib's gzread behind a streambuf: 64 KiB at a time, errors kept for damaged().
class InputFile::GzipBuffer : public std::streambuf {
 public:
  explicit GzipBuffer(const std::string& path) : file_(gzopen(path.c_str(), "rb")) {
    if (file_ == nullptr) throw std::runtime_error("cannot open " + path);
    gzbuffer(file_, 1U << 17);
  }
  ~GzipBuffer() override { gzclose(file_); }
  GzipBuffer(const GzipBuffer&) = delete;
  GzipBuffer& operator=(const GzipBuffer&) = delete;

  double compressed_offset() const { return static_cast<double>(gzoffset(file_)); }
  const std::string& error() const { return error_; }

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    const int got = gzread(file_, data_.data(), static_cast<unsigned>(data_.size()));
    if (got <= 0) {
      int code = Z_OK;
      const char* message = gzerror(file_, &code);
      // A truncated member ends with Z_BUF_ERROR ("unexpected end of file"), damage with Z_DATA_ERROR.
      if (got < 0 || (code != Z_OK && code != Z_STREAM_END)) error_ = message != nullptr ? message : "gzip read error";
      return traits_type::eof();
    }
    setg(data_.data(), data_.data(), data_.data() + got);
    return traits_type::to_int_type(*gptr());
  }

 private:
  gzFile file_;
  std::array<char, 1U << 16> data_{};
  std::string error_;
};

namespace {

bool has_gzip_magic(const std::string& path) {
  std::ifstream probe(path, std::ios::binary);
  unsigned char magic[2] = {0, 0};
  probe.read(reinterpret_cast<char*>(magic), 2);
  return probe.gcount() == 2 && magic[0] == 0x1F && magic[1] == 0x8B;
}

}  // namespace

bool is_terminal(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return false;
  const bool terminal = ::isatty(fd) == 1;
  ::close(fd);
  return terminal;
}

std::string file_type_problem(const std::string& path, bool accept_terminal) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) return "cannot open " + path + ": " + std::strerror(errno);
  if (S_ISDIR(info.st_mode)) return path + " is a directory, not a file";
  if (S_ISCHR(info.st_mode) && accept_terminal && is_terminal(path)) return {};
  if (S_ISCHR(info.st_mode) || S_ISBLK(info.st_mode)) return path + " is a device, not a file of records";
  if (S_ISSOCK(info.st_mode)) return path + " is a socket, not a file";
  return {};  // a regular file or a pipe (FIFO)
}

InputFile::InputFile(const std::string& path, const std::string& what, bool accept_terminal) : path_(path) {
  std::error_code error;
  const std::string problem = file_type_problem(path, accept_terminal);
  if (!problem.empty()) throw std::runtime_error(what + ": " + problem);
  struct stat info {};
  const bool pipe = ::stat(path.c_str(), &info) == 0 && (S_ISFIFO(info.st_mode) || S_ISCHR(info.st_mode));
  if (!pipe) {  // a pipe is opened once: its bytes cannot be probed and read again
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw std::runtime_error(what + ": cannot open " + path + ": " + std::strerror(errno));
  }
  size_bytes_ = static_cast<double>(std::filesystem::file_size(path, error));
  if (error) size_bytes_ = 0;
  compressed_ = !pipe && has_gzip_magic(path);
  if (compressed_) {
    auto gzip = std::make_unique<GzipBuffer>(path);
    gzip_ = gzip.get();
    buffer_ = std::move(gzip);
  } else {
    auto file = std::make_unique<std::filebuf>();
    if (file->open(path, std::ios::in | std::ios::binary) == nullptr) {
      throw std::runtime_error(what + ": cannot open " + path + ": " + std::strerror(errno));
    }
    buffer_ = std::move(file);
  }
  stream_ = std::make_unique<std::istream>(buffer_.get());
}

InputFile::~InputFile() = default;

double InputFile::fraction_read() {
  if (size_bytes_ <= 0) return 0;
  double position = 0;
  if (gzip_ != nullptr) {
    position = gzip_->compressed_offset();
  } else {
    position = static_cast<double>(buffer_->pubseekoff(0, std::ios::cur, std::ios::in));
  }
  return position < 0 ? 0 : position / size_bytes_;
}

bool InputFile::damaged() const { return gzip_ != nullptr && !gzip_->error().empty(); }

std::string InputFile::damage() const { return gzip_ != nullptr ? gzip_->error() : std::string(); }

}  // namespace vimu::host::io
