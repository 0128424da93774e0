#pragma once
// Shared by the libFuzzer targets (docs/reliability.md, "Coverage-guided fuzzing"): the bytes of
// an input as a file for readers that need a path, and the rule that a clean Mortise error is a
// pass while anything else (another exception, a crash, a leak, undefined behaviour) fails.
#include <unistd.h>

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

/// Runs `read`; mortise::Error (and so InputError, OutputError) is the documented way to refuse
/// an input. Every other exception escapes, and libFuzzer reports it as a crash.
template <typename F>
void expect_clean(F&& read) {
  try {
    read();
  } catch (const mortise::Error&) {
  }
}

}  // namespace mortise::fuzz
