#pragma once
// A scratch folder of one test program (named by its prefix and process id), removed with it.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace vimu::test {

struct TempDir {
  explicit TempDir(const std::string& prefix) : path(std::filesystem::temp_directory_path() / (prefix + "-" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  // Writes `text` to NAME inside; returns its path.
  std::string file(const std::string& name, const std::string& text) const {
    std::ofstream((path / name).string()) << text;
    return (path / name).string();
  }
  std::filesystem::path path;
};

}  // namespace vimu::test
