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

// After a failed write (a full disk, a file-size limit) a file of records can end inside one:
// cuts it back to just after its last `delimiter` ('\n' for lines, 0 for COBS packets), so that
// every reader sees whole records only. A descriptor that is not a regular file (a pipe, a
// terminal, /dev/full) is left alone. Cost: reads back the torn record in 4 KiB blocks (through
// /proc/self/fd, so `fd` may be write-only). Returns false, errno set, when the file could not be
// read or cut.
bool cut_to_last_record(int fd, char delimiter = '\n');
// The same for a file by name (after its stream was closed); a missing file is left alone.
bool cut_to_last_record(const std::string& path, char delimiter = '\n');

}  // namespace vimu::drivers
