#pragma once
// Whole-text outputs (reports, DBC, YAML) written so that a failure leaves the user's file as it
// was: the text goes to a temporary file beside it, renamed over it once complete. A path that
// exists and is not a regular file (/dev/null, /dev/full, a FIFO, a terminal) is written in place,
// since renaming onto it would replace the device node. "-" is standard output.
#include <string>
#include <string_view>

namespace vimu::drivers {

// Throws std::runtime_error "cannot write PATH: REASON"; the temporary file is removed then.
// Cost: one write of `text`, one rename.
void write_text_file(const std::string& path, std::string_view text);

}  // namespace vimu::drivers
