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

namespace {
/// "<base>_<step>" of a dataset or piece file of the series (<base>_<step>.vtu, .pvtu,
/// <base>_<step>_p<k>.vtu, each also with ".tmp"), or nullopt for any other name (the .pvd too).
std::optional<std::string_view> series_stem(std::string_view filename, std::string_view base) {
  const auto strip = [&](std::string_view suffix) {
    if (filename.size() < suffix.size() ||
        filename.substr(filename.size() - suffix.size()) != suffix)
      return false;
    filename.remove_suffix(suffix.size());
    return true;
  };
  const auto digits = [](std::string_view d) {
    return !d.empty() &&
           std::all_of(d.begin(), d.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  strip(".tmp");
  const bool pvtu = strip(".pvtu");
  if (!pvtu && !strip(".vtu")) return std::nullopt;
  if (filename.substr(0, base.size()) != base) return std::nullopt;
  if (!pvtu) {  // a piece: "_<step>_p<k>"
    const std::size_t p = filename.rfind("_p");
    if (p != std::string_view::npos && p > base.size() && digits(filename.substr(p + 2)))
      filename = filename.substr(0, p);
  }
  const std::string_view step = filename.substr(base.size());
  if (step.size() < 7 || step.front() != '_' || !digits(step.substr(1))) return std::nullopt;
  return filename;
}
}  // namespace

bool is_series_file(std::string_view filename, std::string_view base) {
  const std::string pvd = std::string(base) + ".pvd";
  return filename == pvd || filename == pvd + ".tmp" || series_stem(filename, base).has_value();
}

namespace {
std::optional<FieldRestriction> restriction_of(const std::optional<VtuPieces>& pieces) {
  if (!pieces) return std::nullopt;
  MORTISE_CHECK(pieces->cells && pieces->n_pieces >= 1 && pieces->piece >= 0 &&
                    pieces->piece < pieces->n_pieces,
                "VTU series in pieces: piece {} of {} (cells given: {})", pieces->piece,
                pieces->n_pieces, pieces->cells != nullptr);
  return FieldRestriction(*pieces->cells);
}
bool keeps_collection(const std::optional<VtuPieces>& pieces) {
  return !pieces || pieces->piece == 0;
}
}  // namespace

VtuSeriesWriter::VtuSeriesWriter(const std::filesystem::path& directory, const std::string& base,
                                 VtuOptions options, std::optional<VtuPieces> pieces)
    : directory_(directory),
      base_(base),
      options_(std::move(options)),
      pieces_(std::move(pieces)),
      restriction_(restriction_of(pieces_)) {
  std::filesystem::create_directories(directory);
  if (keeps_collection(pieces_)) pvd_.emplace(directory / (base + ".pvd"));
}

namespace {

/// The datasets of an existing series up to `up_to_time`; the files of the series that are
/// not among them (nor pieces of them) are removed.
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
    // A dataset of a kept step, or a piece of one, stays; a temporary of an interrupted write
    // does not.
    const std::optional<std::string_view> stem = series_stem(name, base);
    if (name.ends_with(".tmp") || !stem ||
        std::none_of(kept.begin(), kept.end(),
                     [&](const PvdEntry& e) { return series_stem(e.file, base) == stem; }))
      fs::remove(entry.path(), ec);
  }
  return kept;
}

}  // namespace

VtuSeriesWriter::VtuSeriesWriter(const std::filesystem::path& directory, const std::string& base,
                                 VtuOptions options, double up_to_time,
                                 std::optional<VtuPieces> pieces)
    : directory_(directory),
      base_(base),
      options_(std::move(options)),
      pieces_(std::move(pieces)),
      restriction_(restriction_of(pieces_)) {
  if (keeps_collection(pieces_)) {
    pvd_.emplace(directory / (base + ".pvd"), kept_entries(directory, base, up_to_time));
    n_steps_ = static_cast<int>(pvd_->entries().size());
  } else {
    // Process 0 drops the later steps; the others only learn how many steps are kept.
    std::filesystem::create_directories(directory);
    std::error_code ec;
    const std::filesystem::path pvd = directory / (base + ".pvd");
    if (std::filesystem::exists(pvd, ec))
      for (const PvdEntry& e : read_pvd(pvd))
        if (e.time <= up_to_time) ++n_steps_;
  }
}

std::filesystem::path VtuSeriesWriter::write_step(double time, const mesh::Mesh& mesh,
                                                  std::span<const Field> fields) {
  const std::string stem = fmt::format("{}_{:06d}", base_, n_steps_);
  ++n_steps_;
  if (!pieces_) {
    const std::string name = stem + ".vtu";
    const std::filesystem::path path = directory_ / name;
    write_vtu(path, mesh, fields, options_);
    pvd_->add(time, name);
    return path;
  }
  const auto piece_name = [&](int k) { return fmt::format("{}_p{}.vtu", stem, k); };
  const std::filesystem::path path = directory_ / piece_name(pieces_->piece);
  // The piece's fields and the cell field "process" (its process: ParaView shows the partition).
  std::vector<Field> piece_fields;
  try {
    const std::span<const Field> restricted = restriction_->restrict(mesh, fields);
    piece_fields.assign(restricted.begin(), restricted.end());
    process_ids_.assign(pieces_->cells->cells.size(), pieces_->piece);
    piece_fields.push_back(
        cell_field(std::string(piece_array_name), 1, std::span<const std::int32_t>(process_ids_)));
    write_vtu(path, pieces_->cells->mesh, piece_fields, options_);
  } catch (...) {
    if (pieces_->synchronise) pieces_->synchronise(false);
    throw;
  }
  if (pieces_->synchronise) pieces_->synchronise(true);
  if (pvd_) {
    std::vector<std::string> names;
    for (int k = 0; k < pieces_->n_pieces; ++k) names.push_back(piece_name(k));
    write_pvtu(directory_ / (stem + ".pvtu"), piece_fields, names, options_);
    pvd_->add(time, stem + ".pvtu");
  }
  return path;
}

}  // namespace mortise::output
