#pragma once
// ParaView collection (.pvd) of per-step .vtu files, rewritten after every step so that the
// collection on disk is valid after each completed step, and a series writer that does both.
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mortise/mesh/mesh.h"
#include "mortise/output/field.h"
#include "mortise/output/vtu_writer.h"

namespace mortise::output {

/// One dataset of a collection: its time and its file, relative to the .pvd's directory.
struct PvdEntry {
  double time = 0;
  std::string file;
  friend bool operator==(const PvdEntry&, const PvdEntry&) = default;
};

class PvdWriter {
 public:
  /// Creates (truncates) the collection file `pvd_path` with the datasets `entries` (none by
  /// default).
  explicit PvdWriter(std::filesystem::path pvd_path, std::vector<PvdEntry> entries = {});

  /// Appends a dataset and rewrites the .pvd (via a temporary file and a rename).
  void add(double time, const std::string& relative_file);

  const std::vector<PvdEntry>& entries() const { return entries_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  void write() const;

  std::filesystem::path path_;
  std::vector<PvdEntry> entries_;
};

/// Reads the datasets of a .pvd collection (times written with 17 significant digits, so they
/// round-trip exactly).
std::vector<PvdEntry> read_pvd(const std::filesystem::path& pvd_path);

/// True for the names of the files a VtuSeriesWriter with `base` writes: <base>.pvd,
/// <base>_<n>.vtu (n at least six digits) and the same with ".tmp" appended (left by an
/// interrupted write). Used to clear a series of an earlier run without touching other files.
bool is_series_file(std::string_view filename, std::string_view base);

/// Writes <directory>/<base>_<step>.vtu per step (step = 0, 1, ... as 6 digits) and keeps
/// <directory>/<base>.pvd up to date. Creates the directory.
class VtuSeriesWriter {
 public:
  VtuSeriesWriter(const std::filesystem::path& directory, const std::string& base,
                  VtuOptions options = {});
  /// Restart: continues the series already in `directory`, keeping its datasets with time <=
  /// `up_to_time` (those of later times, left by the run that is continued, are dropped from the
  /// .pvd and their .vtu files removed). A missing .pvd starts an empty series.
  VtuSeriesWriter(const std::filesystem::path& directory, const std::string& base,
                  VtuOptions options, double up_to_time);

  /// Writes the next step; returns the path of the .vtu written.
  std::filesystem::path write_step(double time, const mesh::Mesh& mesh,
                                   std::span<const Field> fields);

  const PvdWriter& collection() const { return pvd_; }

 private:
  std::filesystem::path directory_;
  std::string base_;
  VtuOptions options_;
  PvdWriter pvd_;
};

}  // namespace mortise::output
