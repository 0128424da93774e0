#include "mortise/meshio/netcdf_header_check.h"

#include "mortise/base/error.h"

namespace mortise::meshio {

namespace {

constexpr std::uint64_t max_name_length = 256;  // NC_MAX_NAME

class HeaderWalker {
 public:
  HeaderWalker(std::span<const unsigned char> bytes, std::uint64_t file_size, std::string file)
      : bytes_(bytes), file_size_(file_size), file_(std::move(file)) {}

  /// False when the header runs past the bytes given (not checked further).
  bool run() {
    version_ = bytes_[3];
    if (version_ != 1 && version_ != 2 && version_ != 5)
      fail_at(3, "netCDF version byte {} (1, 2 or 5 expected)", static_cast<int>(version_));
    pos_ = 4;
    try {
      count("the record count");  // numrecs (or STREAMING)
      const std::uint64_t n_dims = list(0x0A, "dimension");
      std::uint64_t record_dims = 0;
      for (std::uint64_t d = 0; d < n_dims; ++d) {
        name("dimension");
        if (count("a dimension length") == 0) ++record_dims;
      }
      if (record_dims > 1) fail_at(pos_, "{} unlimited dimensions (at most one)", record_dims);
      attributes();
      const std::uint64_t n_vars = list(0x0B, "variable");
      for (std::uint64_t v = 0; v < n_vars; ++v) {
        name("variable");
        const std::uint64_t rank = count("a variable's dimension count", version_ == 5 ? 8 : 4);
        for (std::uint64_t r = 0; r < rank; ++r) {
          const std::size_t at = pos_;
          const std::uint64_t id = word(version_ == 5 ? 8 : 4);
          if (id >= n_dims)
            fail_at(at, "a variable uses dimension id {} of {} dimensions", id, n_dims);
        }
        attributes();
        type_size(word(4));
        word(version_ == 5 ? 8 : 4);  // vsize (may be capped for large variables)
        const std::size_t at = pos_;
        const std::uint64_t begin = word(version_ == 1 ? 4 : 8);
        if (begin > file_size_)
          fail_at(at, "a variable's data begins at byte {}, after the end of the file ({} bytes)",
                  begin, file_size_);
      }
    } catch (const Truncated&) {
      return false;
    }
    return true;
  }

 private:
  struct Truncated {};

  template <typename... Args>
  [[noreturn]] void fail_at(std::size_t offset, fmt::format_string<Args...> format,
                            Args&&... args) const {
    throw InputError(SourceLocation{file_, 0, 0}, "",
                     fmt::format("not a valid netCDF (Exodus II) file: header byte {}: {}", offset,
                                 fmt::format(format, std::forward<Args>(args)...)));
  }

  std::uint64_t word(int size) {
    if (pos_ + size > bytes_.size()) {
      if (pos_ + size > file_size_) fail_at(pos_, "the file ends inside its header (truncated?)");
      throw Truncated{};
    }
    std::uint64_t value = 0;
    for (int i = 0; i < size; ++i) value = (value << 8) | bytes_[pos_ + i];
    pos_ += size;
    return value;
  }

  /// A count of things that each take at least `min_bytes` of the rest of the file.
  std::uint64_t count(const char* what, std::uint64_t min_bytes = 0) {
    const std::size_t at = pos_;
    const std::uint64_t n = word(version_ == 5 ? 8 : 4);
    if (version_ != 5 && n == 0xFFFFFFFFu) return n;  // STREAMING record count
    if (min_bytes > 0 && n > (file_size_ - pos_) / min_bytes)
      fail_at(at, "{} = {}, more than the {} bytes left in the file hold", what, n,
              file_size_ - pos_);
    return n;
  }

  /// ABSENT (two zeros) or the tag and the element count.
  std::uint64_t list(std::uint32_t tag, const char* what) {
    const std::size_t at = pos_;
    const std::uint64_t t = word(4);
    if (t != 0 && t != tag)
      fail_at(at, "tag {:#x} where the {} list ({:#x}) or nothing was expected", t, what, tag);
    const std::uint64_t n = count(what, 8);
    if (t == 0 && n != 0) fail_at(at, "an absent {} list with {} elements", what, n);
    return n;
  }

  void skip(std::uint64_t n) {
    const std::uint64_t padded = (n + 3) / 4 * 4;
    if (padded > file_size_ - pos_) fail_at(pos_, "the file ends inside its header (truncated?)");
    if (pos_ + padded > bytes_.size()) throw Truncated{};
    pos_ += padded;
  }

  void name(const char* what) {
    const std::size_t at = pos_;
    const std::uint64_t n = count("a name length");
    if (n == 0 || n > max_name_length)
      fail_at(at, "a {} name of {} characters (1 to {} allowed)", what, n, max_name_length);
    skip(n);
  }

  std::uint64_t type_size(std::uint64_t type) {
    switch (type) {
      case 1:  // byte
      case 2:  // char
        return 1;
      case 3:  // short
        return 2;
      case 4:  // int
      case 5:  // float
        return 4;
      case 6:  // double
        return 8;
      default:
        if (version_ == 5 && type >= 7 && type <= 11)
          return type == 7 ? 1 : type == 8 ? 2 : type == 9 ? 4 : 8;
        fail_at(pos_ - 4, "unknown netCDF type {}", type);
    }
  }

  void attributes() {
    const std::uint64_t n = list(0x0C, "attribute");
    for (std::uint64_t a = 0; a < n; ++a) {
      name("attribute");
      const std::uint64_t size = type_size(word(4));
      const std::size_t at = pos_;
      const std::uint64_t values = count("an attribute's value count");
      if (values > (file_size_ - pos_) / size)
        fail_at(at, "an attribute of {} values, more than the rest of the file holds", values);
      skip(values * size);
    }
  }

  std::span<const unsigned char> bytes_;
  std::uint64_t file_size_;
  std::string file_;
  std::size_t pos_ = 0;
  int version_ = 1;
};

}  // namespace

void check_netcdf_header(std::span<const unsigned char> bytes, std::uint64_t file_size,
                         const std::string& file) {
  if (bytes.size() < 4 || bytes[0] != 'C' || bytes[1] != 'D' || bytes[2] != 'F') return;
  HeaderWalker(bytes, file_size, file).run();
}

}  // namespace mortise::meshio
