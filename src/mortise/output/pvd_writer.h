#pragma once
// ParaView collection (.pvd) of per-step .vtu files, rewritten after every step so that the
// collection on disk is valid after each completed step, and a series writer that does both.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mortise/mesh/mesh.h"
#include "mortise/output/field.h"
#include "mortise/output/pvtu_writer.h"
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
/// <base>_<n>.vtu (n at least six digits), in pieces <base>_<n>.pvtu and <base>_<n>_p<k>.vtu,
/// and the same with ".tmp" appended (left by an interrupted write). Used to clear a series of
/// an earlier run without touching other files.
bool is_series_file(std::string_view filename, std::string_view base);

/// The cell field of a piece holding its process (piece) number.
inline constexpr std::string_view piece_array_name = "process";

/// A series written in pieces, one per process: this process writes piece `piece` of
/// `n_pieces`, the cells of `cells` (which must outlive the writer). After each piece,
/// `synchronise(written)` is called, also when writing it failed (written = false; the error is
/// rethrown after it): a collective that returns once every piece of the step is on disk and
/// throws when another process's piece failed. Piece 0 then writes the .pvtu and the .pvd.
struct VtuPieces {
  int piece = 0;
  int n_pieces = 1;
  const mesh::SubMesh* cells = nullptr;
  std::function<void(bool written)> synchronise;
};

/// Writes <directory>/<base>_<step>.vtu per step (step = 0, 1, ... as 6 digits) and keeps
/// <directory>/<base>.pvd up to date. Creates the directory. In pieces: <base>_<step>_p<k>.vtu
/// per piece k and <base>_<step>.pvtu, which the .pvd lists.
class VtuSeriesWriter {
 public:
  VtuSeriesWriter(const std::filesystem::path& directory, const std::string& base,
                  VtuOptions options = {}, std::optional<VtuPieces> pieces = {});
  /// Restart: continues the series already in `directory`, keeping its datasets with time <=
  /// `up_to_time` (those of later times, left by the run that is continued, are dropped from the
  /// .pvd and their files removed). A missing .pvd starts an empty series.
  VtuSeriesWriter(const std::filesystem::path& directory, const std::string& base,
                  VtuOptions options, double up_to_time, std::optional<VtuPieces> pieces = {});

  /// Writes the next step (fields of the whole mesh); returns the path of the .vtu (or, in
  /// pieces, of this process's piece) written.
  std::filesystem::path write_step(double time, const mesh::Mesh& mesh,
                                   std::span<const Field> fields);

  /// The collection (process 0 of a series in pieces keeps it; the others have none).
  const PvdWriter& collection() const { return *pvd_; }

 private:
  std::filesystem::path directory_;
  std::string base_;
  VtuOptions options_;
  std::optional<VtuPieces> pieces_;
  std::optional<FieldRestriction> restriction_;
  std::optional<PvdWriter> pvd_;
  std::vector<std::int32_t> process_ids_;
  int n_steps_ = 0;
};

}  // namespace mortise::output
