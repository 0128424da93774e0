#pragma once
// Errors and invariants.
//
// Two levels (CONTRIBUTING.md, "Code style"):
//  * MORTISE_ASSERT(cond, ...) checks internal invariants in debug builds only;
//  * throw Error / InputError for everything a user can cause; the message carries the offending
//    values and where they came from (file:line:column, key path, mesh entity).
#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace mortise {

/// Any failure Mortise reports to its user. what() is a complete, human-readable message.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file or folder Mortise writes (results, summary.json, the log) cannot be created or written:
/// not the input's fault (the program exits with 4, not 3).
class OutputError : public Error {
 public:
  using Error::Error;
};

/// A problem in an input file: where it is and which key.
struct SourceLocation {
  std::string file;  ///< input file path ("" when unknown)
  int line = 0;      ///< 1-based line, 0 when unknown
  int column = 0;    ///< 1-based column, 0 when unknown
  std::string to_string() const;
};

class InputError : public Error {
 public:
  /// @param where  file:line:column of the offending text
  /// @param key_path  dotted path of the key, e.g. "materials[1].E"
  InputError(SourceLocation where, std::string key_path, const std::string& message);
  const SourceLocation& where() const { return where_; }
  const std::string& key_path() const { return key_path_; }

 private:
  SourceLocation where_;
  std::string key_path_;
};

/// Throw mortise::Error with a fmt-formatted message.
template <typename... Args>
[[noreturn]] void fail(fmt::format_string<Args...> format, Args&&... args) {
  throw Error(fmt::format(format, std::forward<Args>(args)...));
}

namespace detail {
[[noreturn]] void assertion_failed(const char* condition, const char* file, int line,
                                   const std::string& message);
}  // namespace detail

}  // namespace mortise

#ifdef NDEBUG
#define MORTISE_ASSERT(condition, ...) ((void)0)
#else
#define MORTISE_ASSERT(condition, ...)                                    \
  do {                                                                    \
    if (!(condition))                                                     \
      ::mortise::detail::assertion_failed(#condition, __FILE__, __LINE__, \
                                          ::fmt::format("" __VA_ARGS__)); \
  } while (false)
#endif

/// Always-on check: throws mortise::Error with the formatted message when condition is false.
#define MORTISE_CHECK(condition, ...)                                     \
  do {                                                                    \
    if (!(condition)) throw ::mortise::Error(::fmt::format(__VA_ARGS__)); \
  } while (false)
