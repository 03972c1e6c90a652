#pragma once
// A text input that may be gzip-compressed (recognised by its magic bytes, not its name):
// one std::istream for every reader, and how far through the file it is for progress bars.
#include <istream>
#include <memory>
#include <streambuf>
#include <string>

namespace vimu::host::io {

// Why `path` cannot be read as a file of records (empty when it can): missing, a directory,
// a device (a terminal such as a pty is accepted when asked) or a socket.
std::string file_type_problem(const std::string& path, bool accept_terminal = false);

class InputFile {
 public:
  // Throws std::runtime_error "WHAT: PATH problem" when it cannot be opened (with the
  // system's reason) or is a directory, a device or a socket (a pipe is read as it comes; a
  // terminal, e.g. a pty, when accept_terminal).
  explicit InputFile(const std::string& path, const std::string& what = "input", bool accept_terminal = false);
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  std::istream& stream() { return *stream_; }
  const std::string& path() const { return path_; }
  bool compressed() const { return compressed_; }
  // Fraction of the file's bytes consumed so far (compressed bytes for gzip), 0..1.
  double fraction_read();
  // True when the compressed data was damaged or truncated (the stream then ends early).
  bool damaged() const;
  std::string damage() const;

 private:
  class GzipBuffer;
  std::string path_;
  bool compressed_ = false;
  double size_bytes_ = 0;
  std::unique_ptr<std::streambuf> buffer_;
  std::unique_ptr<std::istream> stream_;
  GzipBuffer* gzip_ = nullptr;  // buffer_ when compressed
};

}  // namespace vimu::host::io
