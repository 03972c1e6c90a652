#pragma once
// `vimu host --log-dir`: one session per folder. A folder that holds an earlier session's files
// (frames.log, imuN.csv, ...) is refused, so two runs never mix, unless the user asks to replace
// it; an input that is one of the files a session writes (a recording replayed into its own
// folder) is refused always.
#include <string>
#include <vector>

#include "vimu/host/io/path_guard.hpp"

namespace vimu::host::io {

// Whether a file name is one a host session writes in its folder.
bool is_session_file(const std::string& name);

// Makes `log_dir` ready (created if missing). Throws std::runtime_error naming the files when
// an input is one of the session's files, or when an earlier session is there and `replace`
// is false; with `replace`, that session's files are removed first (nothing else is touched).
void prepare_session_folder(const std::string& log_dir, const std::vector<NamedPath>& inputs, bool replace);

}  // namespace vimu::host::io
