#include "mortise/meshio/exodus_layout_check.h"

#include <netcdf.h>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "mortise/base/error.h"

namespace mortise::meshio {

namespace {

constexpr std::size_t max_title = 80;      // MAX_LINE_LENGTH: ex_get_init's buffer
constexpr std::size_t max_type_name = 32;  // MAX_STR_LENGTH: ex_get_block's buffer

/// A netCDF file open for reading, closed on destruction.
class NetcdfFile {
 public:
  NetcdfFile(const std::filesystem::path& path, const std::string& file) : file_(file) {
    const int status = nc_open(path.c_str(), NC_NOWRITE, &id_);
    if (status != NC_NOERR) {
      id_ = -1;
      fail(fmt::format("libnetcdf cannot open it ({})", nc_strerror(status)));
    }
  }
  ~NetcdfFile() {
    if (id_ >= 0) nc_close(id_);
  }
  NetcdfFile(const NetcdfFile&) = delete;
  NetcdfFile& operator=(const NetcdfFile&) = delete;

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(SourceLocation{file_, 0, 0}, "",
                     fmt::format("not a valid Exodus II file: {}", what));
  }

  int id() const { return id_; }

 private:
  std::string file_;
  int id_ = -1;
};

struct Attribute {
  nc_type type = NC_NAT;
  std::size_t length = 0;
};

std::optional<Attribute> attribute(int id, int var, const char* name) {
  Attribute a;
  if (nc_inq_att(id, var, name, &a.type, &a.length) != NC_NOERR) return std::nullopt;
  return a;
}

/// `name` = `prefix` followed by a positive decimal number (connect12 -> "12").
std::optional<std::string_view> numbered(std::string_view name, std::string_view prefix) {
  if (name.size() <= prefix.size() || name.substr(0, prefix.size()) != prefix) return {};
  const std::string_view digits = name.substr(prefix.size());
  int k = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), k);
  if (ec != std::errc() || end != digits.data() + digits.size() || k < 1) return {};
  return digits;
}

/// The dimensions the Exodus II conventions give the variable `name` when libexodus reads it
/// whole; nothing for a variable Mortise does not read.
std::optional<std::vector<std::string>> conventional_dimensions(std::string_view name) {
  using V = std::vector<std::string>;
  if (name == "coordx" || name == "coordy" || name == "coordz") return V{"num_nodes"};
  if (name == "coord") return V{"num_dim", "num_nodes"};
  if (name == "eb_prop1") return V{"num_el_blk"};
  if (name == "ns_prop1") return V{"num_node_sets"};
  if (name == "ss_prop1") return V{"num_side_sets"};
  if (name == "eb_names") return V{"num_el_blk", "len_name"};
  if (name == "ns_names") return V{"num_node_sets", "len_name"};
  if (name == "ss_names") return V{"num_side_sets", "len_name"};
  const auto k = [](std::string_view digits) { return std::string(digits); };
  if (const auto d = numbered(name, "connect"))
    return V{"num_el_in_blk" + k(*d), "num_nod_per_el" + k(*d)};
  if (const auto d = numbered(name, "node_ns")) return V{"num_nod_ns" + k(*d)};
  if (const auto d = numbered(name, "elem_ss")) return V{"num_side_ss" + k(*d)};
  if (const auto d = numbered(name, "side_ss")) return V{"num_side_ss" + k(*d)};
  return std::nullopt;
}

std::string list(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return "(" + out + ")";
}

void check_globals(const NetcdfFile& nc) {
  const int id = nc.id();
  // Read by libexodus into one number each.
  for (const char* name :
       {"version", "api_version", "api version", "floating_point_word_size",
        "floating point word size", "file_size", "int64_status", "maximum_name_length"}) {
    const auto a = attribute(id, NC_GLOBAL, name);
    if (a && (a->type == NC_CHAR || a->type == NC_STRING || a->type > NC_UINT64 || a->length != 1))
      nc.fail(
          fmt::format("the global attribute '{}' is not one number ({} values of netCDF "
                      "type {})",
                      name, a->length, a->type));
  }
  if (!attribute(id, NC_GLOBAL, "version")) nc.fail("it has no global attribute 'version'");
  double version = 0;
  nc_get_att_double(id, NC_GLOBAL, "version", &version);
  if (!(static_cast<float>(version) >= 2.0f))
    nc.fail(fmt::format("Exodus II version {} (2.0 or later is read)", version));
  double word_size = 0;  // under its name since database version 2.02, or the old one
  if (nc_get_att_double(id, NC_GLOBAL, "floating_point_word_size", &word_size) != NC_NOERR &&
      nc_get_att_double(id, NC_GLOBAL, "floating point word size", &word_size) != NC_NOERR)
    nc.fail("it has no global attribute 'floating_point_word_size'");
  if (word_size != 4 && word_size != 8)
    nc.fail(fmt::format("floating-point word size {} (4 or 8 expected)", word_size));
  if (const auto title = attribute(id, NC_GLOBAL, "title"))
    if (title->type != NC_CHAR || title->length > max_title)
      nc.fail(
          fmt::format("the title is not text of at most {} characters ({} values of netCDF "
                      "type {})",
                      max_title, title->length, title->type));
}

void check_dimensions(const NetcdfFile& nc, std::uintmax_t file_size) {
  int n_dims = 0;
  if (nc_inq_ndims(nc.id(), &n_dims) != NC_NOERR) nc.fail("its dimensions cannot be listed");
  for (int d = 0; d < n_dims; ++d) {
    char name[NC_MAX_NAME + 1];
    std::size_t length = 0;
    if (nc_inq_dim(nc.id(), d, name, &length) != NC_NOERR)
      nc.fail(fmt::format("dimension {} cannot be inquired", d));
    if (length > max_declared_values(file_size))
      nc.fail(
          fmt::format("dimension '{}' = {}, more than a file of {} bytes can hold (corrupt or "
                      "truncated)",
                      name, length, file_size));
  }
}

void check_variables(const NetcdfFile& nc) {
  const int id = nc.id();
  int n_vars = 0;
  if (nc_inq_nvars(id, &n_vars) != NC_NOERR) nc.fail("its variables cannot be listed");
  char name[NC_MAX_NAME + 1];
  int dims[NC_MAX_VAR_DIMS];
  for (int v = 0; v < n_vars; ++v) {
    int n_dims = 0;
    if (nc_inq_varname(id, v, name) != NC_NOERR || nc_inq_varndims(id, v, &n_dims) != NC_NOERR ||
        n_dims < 0 || n_dims > NC_MAX_VAR_DIMS || nc_inq_vardimid(id, v, dims) != NC_NOERR)
      nc.fail(fmt::format("variable {} cannot be inquired", v));
    const auto expected = conventional_dimensions(name);
    if (!expected) continue;
    std::vector<std::string> actual;
    for (int d = 0; d < n_dims; ++d) {
      char dim_name[NC_MAX_NAME + 1];
      if (nc_inq_dimname(id, dims[d], dim_name) != NC_NOERR)
        nc.fail(
            fmt::format("variable '{}' uses dimension id {}, which does not exist", name, dims[d]));
      actual.emplace_back(dim_name);
    }
    if (actual != *expected)
      nc.fail(fmt::format("variable '{}' has the dimensions {}, Exodus II gives it {}", name,
                          list(actual), list(*expected)));
    if (numbered(name, "connect"))
      if (const auto type = attribute(id, v, "elem_type"))
        if (type->type != NC_CHAR || type->length > max_type_name)
          nc.fail(fmt::format("the element type of '{}' is not text of at most {} characters", name,
                              max_type_name));
  }
}

}  // namespace

std::uintmax_t max_declared_values(std::uintmax_t file_size) {
  return 64 * std::max<std::uintmax_t>(file_size, 1);
}

void check_exodus_layout(const std::filesystem::path& path, const std::string& file) {
  const NetcdfFile nc(path, file);
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  check_globals(nc);
  check_dimensions(nc, ec ? 0 : size);
  check_variables(nc);
}

}  // namespace mortise::meshio
