// Atomic file replacement: write to a temporary name in the target's directory, then rename.
// A reader (ParaView, a resumed run) sees either the old file or the complete new one, never a
// partial one, even if the process is killed mid-write. (rename(2) is atomic within one file
// system; no fsync is done, so this protects against crashes of the process, not of the machine.)
#pragma once
#include <filesystem>
#include <functional>
#include <string>

namespace pellet::io {

// Temporary name used for `target`: ".<name>.tmp" in the same directory.
std::filesystem::path temp_path_for(const std::filesystem::path& target);

// Calls write(tmp) and renames tmp onto target. If `write` throws, or the directory is missing,
// or the rename fails, the temporary is removed and std::runtime_error naming `target` is thrown.
void write_atomically(const std::filesystem::path& target,
                      const std::function<void(const std::filesystem::path& tmp)>& write);

// Removes the temporaries (".<name>.tmp") that a process killed mid-write (SIGKILL, power
// loss of the process) left in `dir`; returns how many. Other files are left alone.
size_t remove_stale_temporaries(const std::filesystem::path& dir);

// Replaces `target` atomically with `text`.
void write_text_atomically(const std::filesystem::path& target, const std::string& text);

}  // namespace pellet::io
