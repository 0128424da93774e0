#include "mortise/meshio/exodus_file.h"

#include <exodusII.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <vector>

#include "mortise/base/error.h"
#include "mortise/meshio/exodus_layout_check.h"
#include "mortise/meshio/netcdf_header_check.h"

namespace mortise::meshio {

namespace {
std::string library_message() {
  const char* message = nullptr;
  const char* function = nullptr;
  int code = 0;
  ex_get_err(&message, &function, &code);
  return fmt::format("{} in {}, code {}", message ? message : "", function ? function : "?", code);
}
}  // namespace

ExodusFile::ExodusFile(const std::filesystem::path& path, Mode mode) : file_(path.string()) {
  int compute_word_size = sizeof(double);
  int io_word_size = sizeof(double);
  if (mode == Mode::create) {
    id_ = ex_create(file_.c_str(), EX_CLOBBER, &compute_word_size, &io_word_size);
    MORTISE_CHECK(id_ >= 0, "Exodus: cannot create '{}' ({})", file_, library_message());
  } else {
    MORTISE_CHECK(std::filesystem::exists(path), "Exodus: file '{}' does not exist", file_);
    {
      // libnetcdf trusts the header's counts (a damaged one costs it minutes of allocation):
      // netcdf_header_check.h looks at them first.
      const std::uint64_t size = std::filesystem::file_size(path);
      std::vector<unsigned char> head(std::min<std::uint64_t>(size, 16u << 20));
      std::ifstream in(path, std::ios::binary);
      in.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()));
      MORTISE_CHECK(in, "Exodus: cannot read '{}'", file_);
      check_netcdf_header(head, size, file_);
    }
    // ...and libexodus trusts the layout (buffers sized by convention, not by the variable).
    check_exodus_layout(path, file_);
    io_word_size = 0;  // take the file's
    float version = 0;
    id_ = ex_open(file_.c_str(), mode == Mode::read ? EX_READ : EX_WRITE, &compute_word_size,
                  &io_word_size, &version);
    MORTISE_CHECK(id_ >= 0, "Exodus: cannot open '{}' as an Exodus II file ({})", file_,
                  library_message());
    // libexodus 6.02 takes the API integer width from the file's int64_status attribute too: a
    // file saying "64-bit API" made it write 8-byte integers into Mortise's int buffers. Mortise
    // reads through the 32-bit API, whatever the file stores.
    ex_set_int64_status(id_, 0);
  }
}

ExodusFile::~ExodusFile() {
  if (id_ >= 0) ex_close(id_);
}

void ExodusFile::check(int status, const std::string& what) const {
  MORTISE_CHECK(status >= 0, "Exodus: {}: {} failed (status {}: {})", file_, what, status,
                library_message());
}

int ExodusFile::prepare_names() const {
  const int max_name =
      std::max<int>(32, static_cast<int>(ex_inquire_int(id_, EX_INQ_DB_MAX_USED_NAME_LENGTH)));
  check(ex_set_max_name_length(id_, max_name), "setting the name length");
  return max_name;
}

std::vector<int> ExodusFile::ids(int type, int count) const {
  const auto n = ex_inquire_int(id_, static_cast<ex_inquiry>(count));
  std::vector<int> out(static_cast<std::size_t>(std::max<int64_t>(n, 0)));
  if (!out.empty())
    check(ex_get_ids(id_, static_cast<ex_entity_type>(type), out.data()), "reading ids");
  return out;
}

void ExodusFile::close() {
  const int id = id_;
  id_ = -1;
  if (id >= 0) {
    const int status = ex_close(id);
    MORTISE_CHECK(status >= 0, "Exodus: {}: closing failed (status {}: {})", file_, status,
                  library_message());
  }
}

}  // namespace mortise::meshio
