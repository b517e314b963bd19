// Temporary files that must not outlive an interrupted program. Outputs are written to a
// temporary file beside the target and renamed into place (image_io.cpp); a SIGINT, SIGTERM or
// SIGHUP mid-write would leave that file behind. While registered here, such files are removed by
// a signal handler, which then lets the signal take its default action (so the exit status still
// says which signal ended the program).
#pragma once

#include <string>

namespace darkroom {

// Registers `path` for removal on SIGINT/SIGTERM/SIGHUP; installs the handler on first use, for
// each of those signals still at its default disposition (a program's own handler is kept).
// At most 64 files at once (the rest are not covered; asserted in debug builds).
void register_temp_file(const std::string& path);
// The file was renamed into place or removed: the handler must no longer touch it.
void unregister_temp_file(const std::string& path);
// Removes every registered file now; async-signal-safe, for a program's own signal handler.
void remove_temp_files_now();

// SIGKILL cannot be caught: a process killed mid-write leaves its temporary file. Writers call
// this before writing `target` again: it removes the files in target's folder named
// `prefix` + <pid> + anything, whose process <pid> no longer exists (a live writer's are kept).
void remove_stale_temp_files(const std::string& folder, const std::string& prefix);

}  // namespace darkroom
