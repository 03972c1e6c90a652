#include "vimu/host/io/path_guard.hpp"

#include <sys/stat.h>

#include <stdexcept>

namespace vimu::host::io {

bool same_file(const std::string& a, const std::string& b) {
  if (a.empty() || b.empty() || a == "-" || b == "-") return false;
  struct stat first {};
  struct stat second {};
  if (::stat(a.c_str(), &first) != 0 || ::stat(b.c_str(), &second) != 0) return false;
  return first.st_dev == second.st_dev && first.st_ino == second.st_ino;
}

void refuse_outputs_over_inputs(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs) {
  for (const NamedPath& output : outputs) {
    for (const NamedPath& input : inputs) {
      if (!same_file(output.path, input.path)) continue;
      throw std::runtime_error(output.what + " " + output.path + " is " + input.what + " " + input.path +
                               ": writing it would destroy the input; write elsewhere");
    }
  }
}

}  // namespace vimu::host::io
