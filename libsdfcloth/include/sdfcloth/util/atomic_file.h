// Atomic file output: write to a temp file in the target folder, then rename over the target,
// so a crash, a kill or an exception never leaves a half-written file under the final name.
#pragma once

#include <functional>
#include <string>

namespace sdfcloth {

/// Calls write(tempPath) with a fresh temp path in the same folder as `path` (so the rename
/// stays on one file system), fsyncs the result and renames it to `path`. If write throws, or
/// the rename fails, the temp file is removed and the error propagates (IoError for rename).
/// The folder of `path` must exist.
void writeFileAtomically(const std::string& path,
                         const std::function<void(const std::string& tempPath)>& write);

/// Same, for callers that have the whole content in memory.
void writeFileAtomically(const std::string& path, const std::string& content);

} // namespace sdfcloth
