#include "mortise/meshio/descriptor_guard.h"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <string>
#include <system_error>

namespace mortise::meshio {

namespace fs = std::filesystem;

DescriptorGuard::DescriptorGuard(const fs::path& file) : file_(file), before_(open_on(file)) {}

std::vector<int> DescriptorGuard::open_on(const fs::path& file) noexcept {
  std::vector<int> out;
  std::error_code ec;
  const fs::path target = fs::weakly_canonical(file, ec);
  if (ec) return out;
  for (fs::directory_iterator it("/proc/self/fd", ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code link_ec;
    const fs::path linked = fs::read_symlink(it->path(), link_ec);
    if (link_ec || linked != target) continue;
    const std::string name = it->path().filename().string();
    int fd = -1;
    const auto [last, parse_ec] = std::from_chars(name.data(), name.data() + name.size(), fd);
    if (parse_ec == std::errc() && last == name.data() + name.size()) out.push_back(fd);
  }
  return out;
}

int DescriptorGuard::close_new() const noexcept {
  int closed = 0;
  for (int fd : open_on(file_))
    if (std::find(before_.begin(), before_.end(), fd) == before_.end() && ::close(fd) == 0)
      ++closed;
  return closed;
}

}  // namespace mortise::meshio
