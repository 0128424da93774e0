#pragma once
// Minimal leveled logging to stdout/stderr, optionally copied to a log file. The command-line
// program sets the level (--quiet, --verbose, --debug); the library never prints below the
// current level.
//
// A run copies what it prints to <output directory>/mortise.log (open_file / FileLog): every line
// shown on the terminal, and with --quiet still the lines of the normal level (progress, checks,
// timings), so the file is a useful record of any run.
#include <fmt/format.h>

#include <filesystem>
#include <string_view>

namespace mortise::log {

enum class Level { quiet = 0, normal = 1, verbose = 2, debug = 3 };

void set_level(Level level);
/// The terminal's level.
Level level();
/// Whether anything is printed on the terminal (stdout, stderr); the log file is unaffected.
/// Off on all but the first of several MPI processes (solver/processes.h).
void set_terminal(bool enabled);

/// Starts copying every printed line to `path` (truncated, or appended to with `append`; created
/// with its directory). Replaces
/// a file opened before. Throws mortise::Error when the file cannot be opened.
void open_file(const std::filesystem::path& path, bool append = false);
/// Stops copying (flushes and closes the file); nothing happens when no file is open.
void close_file();
/// Writes one line to the log file only (e.g. an error the caller reports on the terminal).
void file_only(std::string_view line);

/// open_file() for the lifetime of the object.
class FileLog {
 public:
  explicit FileLog(const std::filesystem::path& path, bool append = false) {
    open_file(path, append);
  }
  ~FileLog() { close_file(); }
  FileLog(const FileLog&) = delete;
  FileLog& operator=(const FileLog&) = delete;
};

namespace impl {
enum class Stream { out, err };
/// Whether a message of `level` goes anywhere (the terminal or the file).
bool wanted(Level level);
/// Prints `prefix` + `text` + newline where `level` is wanted (always on the terminal for
/// Level::quiet, the level of warnings and errors).
void emit(Level level, Stream stream, std::string_view prefix, std::string_view text);
}  // namespace impl

/// Progress and results (shown unless --quiet).
template <typename... Args>
void info(fmt::format_string<Args...> format, Args&&... args) {
  if (impl::wanted(Level::normal))
    impl::emit(Level::normal, impl::Stream::out, "",
               fmt::format(format, std::forward<Args>(args)...));
}

/// Details (shown with --verbose).
template <typename... Args>
void detail(fmt::format_string<Args...> format, Args&&... args) {
  if (impl::wanted(Level::verbose))
    impl::emit(Level::verbose, impl::Stream::out, "",
               fmt::format(format, std::forward<Args>(args)...));
}

/// Debugging details (shown with --debug).
template <typename... Args>
void debug(fmt::format_string<Args...> format, Args&&... args) {
  if (impl::wanted(Level::debug))
    impl::emit(Level::debug, impl::Stream::out, "",
               fmt::format(format, std::forward<Args>(args)...));
}

/// Warnings: something the user should know, the run goes on (always shown, on stderr).
template <typename... Args>
void warning(fmt::format_string<Args...> format, Args&&... args) {
  impl::emit(Level::quiet, impl::Stream::err,
             "warning: ", fmt::format(format, std::forward<Args>(args)...));
}

/// Errors: the run (or command) failed (always shown, on stderr).
template <typename... Args>
void error(fmt::format_string<Args...> format, Args&&... args) {
  impl::emit(Level::quiet, impl::Stream::err,
             "error: ", fmt::format(format, std::forward<Args>(args)...));
}

/// Notices that are neither warnings nor errors but must be seen even with --quiet, e.g. that a
/// run was interrupted (always shown, on stderr, without a prefix).
template <typename... Args>
void notice(fmt::format_string<Args...> format, Args&&... args) {
  impl::emit(Level::quiet, impl::Stream::err, "", fmt::format(format, std::forward<Args>(args)...));
}

}  // namespace mortise::log
