#pragma once
// Shared by the libFuzzer targets (docs/reliability.md, "Coverage-guided fuzzing"): the bytes of
// an input as a file for readers that need a path, and the rule that a clean Mortise error is a
// pass while anything else (another exception, a crash, a leak, a file left open, undefined
// behaviour) fails.
#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "mortise/base/error.h"

namespace mortise::fuzz {

/// A per-process scratch file `mortise_fuzz_<pid><suffix>` in the temporary folder, rewritten
/// with every input and removed at exit.
class ScratchFile {
 public:
  explicit ScratchFile(const std::string& suffix)
      : path_(std::filesystem::temp_directory_path() /
              ("mortise_fuzz_" + std::to_string(::getpid()) + suffix)) {}
  ~ScratchFile() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;

  const std::filesystem::path& write(const std::uint8_t* data, std::size_t size) const {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    out.close();
    if (!out) std::abort();  // the fuzzer's own environment is broken, not the reader
    return path_;
  }

 private:
  std::filesystem::path path_;
};

/// The lowest free file descriptor (POSIX gives it to the next open).
inline int lowest_free_descriptor() {
  const int fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (fd < 0) std::abort();
  ::close(fd);
  return fd;
}

/// Runs `read`; mortise::Error (and so InputError, OutputError) is the documented way to refuse
/// an input. Every other exception escapes, and libFuzzer reports it as a crash. A reader that
/// leaves a file open (libexodus did on files it refuses, and a long session then ran out of
/// descriptors) aborts at once, on the input that did it.
template <typename F>
void expect_clean(F&& read) {
  const int free_before = lowest_free_descriptor();
  try {
    read();
  } catch (const mortise::Error&) {
  }
  if (lowest_free_descriptor() != free_before) {
    std::fprintf(stderr, "mortise fuzz: the reader left a file descriptor open\n");
    std::abort();
  }
}

}  // namespace mortise::fuzz
