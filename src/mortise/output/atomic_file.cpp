#include "mortise/output/atomic_file.h"

#include <cerrno>
#include <cstring>
#include <fstream>

#include "mortise/base/error.h"

namespace mortise::output {

void write_file_atomically(const std::filesystem::path& path, std::string_view bytes,
                           const std::string& context) {
  write_file_atomically(
      path,
      [&](std::ostream& out) {
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
      },
      context);
}

void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write,
                           const std::string& context) {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  std::error_code ec;
  {
    std::ofstream file(tmp, std::ios::binary | std::ios::trunc);
    MORTISE_CHECK(file.good(), "{}: cannot open '{}' for writing: {}", context, tmp.string(),
                  std::strerror(errno));
    errno = 0;
    write(file);
    file.close();  // the last buffered bytes are written here: checked too
    if (file.fail()) {
      const int error = errno;
      std::filesystem::remove(tmp, ec);
      fail("{}: writing '{}' failed: {}", context, path.string(),
           error ? std::strerror(error) : "unknown error");
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    fail("{}: cannot rename '{}' to '{}': {}", context, tmp.string(), path.string(), ec.message());
  }
}

}  // namespace mortise::output
