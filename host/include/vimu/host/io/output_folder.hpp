#pragma once
// A command's output folder holds one run: a folder that exists and is not empty (an earlier
// run's files would mix with this run's) is refused, unless the user asks to replace it and it
// is the kind of folder the command writes (it holds `marker`); then its contents are removed
// first. An input inside the folder is never removed.
#include <string>
#include <vector>

#include "vimu/host/io/path_guard.hpp"

namespace vimu::host::io {

// Throws std::runtime_error naming the folder and what is in it. Cost: one directory listing
// (and, when replacing, the removal).
void prepare_output_folder(const std::string& option, const std::string& folder, const std::string& marker,
                           const std::vector<NamedPath>& inputs, bool replace);

}  // namespace vimu::host::io
