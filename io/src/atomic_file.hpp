#pragma once
// Whole-file replacement that a crash cannot leave half done: the content goes to "<path>.tmp", which is
// then renamed onto <path> (rename(2) replaces the target atomically). A process killed at any moment
// leaves either the old file or the new one at <path>, plus at worst a stale .tmp that the next write
// overwrites. Protects against the process dying, not the machine: nothing is fsync-ed.

#include <string>
#include <string_view>

namespace capsim::io::detail {

/// The temporary name used while <path> is being replaced.
std::string temporary_path(const std::string& path);

/// Writes `content` to <path> through the temporary name. Throws capsim::Error naming the path and the
/// system's reason when it cannot be written.
void write_file_atomically(const std::string& path, std::string_view content);

/// Renames `from` onto `to`, throwing capsim::Error naming both paths and the reason on failure.
void rename_file(const std::string& from, const std::string& to);

/// The whole content of a file; throws capsim::Error naming `what` and the path when it does not exist
/// or cannot be read.
std::string read_file(const std::string& path, const std::string& what);

/// Throws capsim::Error("<what> '<path>' does not exist") unless `path` names an existing file.
void verify_file_exists(const std::string& path, const std::string& what);

} // namespace capsim::io::detail
