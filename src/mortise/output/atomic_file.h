#pragma once
// Writing a whole file so that a reader, or a run that fails half-way (a full disk, a file size
// limit), never sees it partly written: the bytes go to "<path>.tmp", which is closed, checked and
// renamed over `path`. On failure the temporary is removed and `path` is left as it was.
#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <string_view>

namespace mortise::output {

/// Throws mortise::Error "<context>: writing '<path>' failed: <reason>" (the system's reason,
/// e.g. "No space left on device" or "File too large").
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes,
                           const std::string& context);

/// The same, with the bytes written by `write` into the stream (large files written from where
/// their arrays are, with no buffer of the whole).
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write,
                           const std::string& context);

}  // namespace mortise::output
