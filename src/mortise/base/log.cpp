#include "mortise/base/log.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <mutex>

#include "mortise/base/error.h"

namespace mortise::log {
namespace {

std::atomic<Level> current_level{Level::normal};
std::atomic<bool> terminal_enabled{true};
std::atomic<bool> file_open{false};

std::mutex& output_mutex() {
  static std::mutex mutex;
  return mutex;
}

std::ofstream& log_file() {
  static std::ofstream file;
  return file;
}

/// The file records the terminal's lines, and at least those of the normal level.
Level file_level() {
  return std::max(current_level.load(), Level::normal);
}

}  // namespace

void set_level(Level new_level) {
  current_level = new_level;
}

void set_terminal(bool enabled) {
  terminal_enabled = enabled;
}

Level level() {
  return current_level;
}

void open_file(const std::filesystem::path& path, bool append) {
  std::lock_guard lock(output_mutex());
  std::ofstream& file = log_file();
  if (file.is_open()) file.close();
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  file.clear();
  file.open(path, append ? std::ios::app : std::ios::trunc);
  file_open = file.is_open();
  MORTISE_CHECK(file.is_open(), "cannot write the log file '{}'", path.string());
}

void close_file() {
  std::lock_guard lock(output_mutex());
  file_open = false;
  if (log_file().is_open()) log_file().close();
}

void file_only(std::string_view line) {
  std::lock_guard lock(output_mutex());
  if (!file_open) return;
  log_file() << line << '\n';
  log_file().flush();
}

namespace impl {

bool wanted(Level message_level) {
  return current_level.load() >= message_level || (file_open && file_level() >= message_level);
}

void emit(Level message_level, Stream stream, std::string_view prefix, std::string_view text) {
  std::lock_guard lock(output_mutex());
  if (terminal_enabled.load() &&
      (current_level.load() >= message_level || message_level == Level::quiet)) {
    std::FILE* out = stream == Stream::out ? stdout : stderr;
    if (stream == Stream::err) std::fflush(stdout);  // keep the order of the two streams
    fmt::print(out, "{}{}\n", prefix, text);
    std::fflush(out);
  }
  if (file_open && file_level() >= message_level) {
    log_file() << prefix << text << '\n';
    log_file().flush();
  }
}

}  // namespace impl
}  // namespace mortise::log
