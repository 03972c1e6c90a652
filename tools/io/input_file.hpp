#pragma once
// A text input that may be gzip-compressed (recognised by its magic bytes, not its name):
// one std::istream for every reader, and how far through the file it is for progress bars.
#include <istream>
#include <memory>
#include <streambuf>
#include <string>

namespace vimu::tools {

class InputFile {
 public:
  // Throws std::runtime_error naming the path when it cannot be opened or is a directory.
  explicit InputFile(const std::string& path);
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  std::istream& stream() { return *stream_; }
  bool compressed() const { return compressed_; }
  // Fraction of the file's bytes consumed so far (compressed bytes for gzip), 0..1.
  double fraction_read();
  // True when the compressed data was damaged or truncated (the stream then ends early).
  bool damaged() const;
  std::string damage() const;

 private:
  class GzipBuffer;
  bool compressed_ = false;
  double size_bytes_ = 0;
  std::unique_ptr<std::streambuf> buffer_;
  std::unique_ptr<std::istream> stream_;
  GzipBuffer* gzip_ = nullptr;  // buffer_ when compressed
};

}  // namespace vimu::tools
