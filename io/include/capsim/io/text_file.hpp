#pragma once
// Small text files of a run (derived.txt, summary.txt, the launcher's launch/<role> files): written whole or
// not at all.

#include <string>
#include <string_view>

namespace capsim::io {

/// Writes `content` to `path` through a temporary file in the same folder and a rename, so a reader never
/// sees a partial or empty file. A failure (a full or read-only disk) throws capsim::Error naming the file
/// and the system's reason ("cannot write 'x' (writing 'x.tmp' failed: No space left on device)") and
/// leaves no temporary file behind.
void write_text_file(const std::string& path, std::string_view content);

} // namespace capsim::io
