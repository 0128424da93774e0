#include "mortise/output/pvd_writer.h"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <regex>
#include <sstream>

#include "mortise/base/error.h"
#include "mortise/output/atomic_file.h"

namespace mortise::output {

PvdWriter::PvdWriter(std::filesystem::path pvd_path, std::vector<PvdEntry> entries)
    : path_(std::move(pvd_path)), entries_(std::move(entries)) {
  write();
}

void PvdWriter::add(double time, const std::string& relative_file) {
  MORTISE_CHECK(relative_file.find_first_of("<>&\"") == std::string::npos,
                "PVD writer ({}): file name '{}' contains an XML special character", path_.string(),
                relative_file);
  entries_.push_back({time, relative_file});
  write();
}

void PvdWriter::write() const {
  std::string out = "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  for (const PvdEntry& e : entries_)
    out +=
        fmt::format("    <DataSet timestep=\"{:.17g}\" part=\"0\" file=\"{}\"/>\n", e.time, e.file);
  out += "  </Collection>\n</VTKFile>\n";
  write_file_atomically(path_, out, "PVD writer");
}

std::vector<PvdEntry> read_pvd(const std::filesystem::path& pvd_path) {
  std::ifstream in(pvd_path);
  MORTISE_CHECK(in.good(), "PVD reader: cannot open '{}'", pvd_path.string());
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  std::vector<PvdEntry> entries;
  static const std::regex dataset(R"(<DataSet\b([^>]*)>)");
  static const std::regex timestep(R"(\btimestep\s*=\s*"([^"]*)\")");
  static const std::regex file(R"(\bfile\s*=\s*"([^"]*)\")");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), dataset);
       it != std::sregex_iterator(); ++it) {
    const std::string attributes = (*it)[1];
    std::smatch t, f;
    MORTISE_CHECK(
        std::regex_search(attributes, t, timestep) && std::regex_search(attributes, f, file),
        "PVD reader ({}): DataSet without timestep or file: <DataSet{}>", pvd_path.string(),
        attributes);
    entries.push_back({std::strtod(t[1].str().c_str(), nullptr), f[1].str()});
  }
  return entries;
}

bool is_series_file(std::string_view filename, std::string_view base) {
  constexpr std::string_view tmp = ".tmp";
  if (filename.size() > tmp.size() && filename.substr(filename.size() - tmp.size()) == tmp)
    filename.remove_suffix(tmp.size());
  if (filename.substr(0, base.size()) != base) return false;
  std::string_view rest = filename.substr(base.size());
  if (rest == ".pvd") return true;
  constexpr std::string_view vtu = ".vtu";
  if (rest.size() < 1 + 6 + vtu.size() || rest.front() != '_' ||
      rest.substr(rest.size() - vtu.size()) != vtu)
    return false;
  const std::string_view digits = rest.substr(1, rest.size() - 1 - vtu.size());
  return std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; });
}

VtuSeriesWriter::VtuSeriesWriter(const std::filesystem::path& directory, const std::string& base,
                                 VtuOptions options)
    : directory_(directory),
      base_(base),
      options_(options),
      pvd_((std::filesystem::create_directories(directory), directory / (base + ".pvd"))) {}

namespace {

/// The datasets of an existing series up to `up_to_time`; the .vtu files of the series that are
/// not among them are removed.
std::vector<PvdEntry> kept_entries(const std::filesystem::path& directory, const std::string& base,
                                   double up_to_time) {
  namespace fs = std::filesystem;
  fs::create_directories(directory);
  const fs::path pvd = directory / (base + ".pvd");
  std::vector<PvdEntry> kept;
  std::error_code ec;
  if (fs::exists(pvd, ec))
    for (const PvdEntry& e : read_pvd(pvd))
      if (e.time <= up_to_time) kept.push_back(e);
  for (const fs::directory_entry& entry : fs::directory_iterator(directory)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file(ec) || !is_series_file(name, base) || name == base + ".pvd")
      continue;
    if (std::none_of(kept.begin(), kept.end(), [&](const PvdEntry& e) { return e.file == name; }))
      fs::remove(entry.path(), ec);
  }
  return kept;
}

}  // namespace

VtuSeriesWriter::VtuSeriesWriter(const std::filesystem::path& directory, const std::string& base,
                                 VtuOptions options, double up_to_time)
    : directory_(directory),
      base_(base),
      options_(options),
      pvd_(directory / (base + ".pvd"), kept_entries(directory, base, up_to_time)) {}

std::filesystem::path VtuSeriesWriter::write_step(double time, const mesh::Mesh& mesh,
                                                  std::span<const Field> fields) {
  const std::string name = fmt::format("{}_{:06d}.vtu", base_, pvd_.entries().size());
  const std::filesystem::path path = directory_ / name;
  write_vtu(path, mesh, fields, options_);
  pvd_.add(time, name);
  return path;
}

}  // namespace mortise::output
