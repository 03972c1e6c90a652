#pragma once
// Outputs never destroy inputs: an output path naming the same file as an input (same device
// and inode, whatever the spelling: a link, "./", "../", a log folder's file) is refused
// before anything is opened for writing.
#include <string>
#include <vector>

namespace vimu::host::io {

struct NamedPath {
  std::string what;  // how the user named it: "--summary-json", "the input"
  std::string path;  // empty or "-" (a standard stream): not a file, never compared
};

// Whether a and b are one existing file. Cost: two stat calls.
bool same_file(const std::string& a, const std::string& b);

// Throws std::runtime_error "WHAT PATH is WHAT PATH: writing it would destroy the input" for the
// first output that is one of the inputs.
void refuse_outputs_over_inputs(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs);

}  // namespace vimu::host::io
