#pragma once
// libgmsh 4.8 and libexodus 6.02 leave the file open when they give up on a damaged one: every
// refused mesh cost a file descriptor, and a long session (the fuzzer's, or a program reading
// many meshes) ran out of them. A DescriptorGuard remembers the descriptors open on a file when
// it is made and, when destroyed (also during unwinding), closes those a library opened since and
// did not close. read_gmsh() runs gmsh::open inside one; Exodus files are checked before
// libexodus opens them instead (exodus_layout_check.h), so that it does not refuse them after.
#include <filesystem>
#include <vector>

namespace mortise::meshio {

class DescriptorGuard {
 public:
  explicit DescriptorGuard(const std::filesystem::path& file);
  ~DescriptorGuard() { close_new(); }
  DescriptorGuard(const DescriptorGuard&) = delete;
  DescriptorGuard& operator=(const DescriptorGuard&) = delete;

  /// Closes the descriptors on the file opened since construction; returns how many.
  int close_new() const noexcept;
  /// The process's descriptors open on `file` (from /proc/self/fd; none where it does not exist).
  static std::vector<int> open_on(const std::filesystem::path& file) noexcept;

 private:
  std::filesystem::path file_;
  std::vector<int> before_;
};

}  // namespace mortise::meshio
