#include "input_file.hpp"

#include <zlib.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace vimu::tools {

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

InputFile::InputFile(const std::string& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) throw std::runtime_error(path + " is a directory, not a file");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw std::runtime_error("cannot open " + path);
  }
  size_bytes_ = static_cast<double>(std::filesystem::file_size(path, error));
  if (error) size_bytes_ = 0;
  compressed_ = has_gzip_magic(path);
  if (compressed_) {
    auto gzip = std::make_unique<GzipBuffer>(path);
    gzip_ = gzip.get();
    buffer_ = std::move(gzip);
  } else {
    auto file = std::make_unique<std::filebuf>();
    if (file->open(path, std::ios::in | std::ios::binary) == nullptr) throw std::runtime_error("cannot open " + path);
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

}  // namespace vimu::tools
