// Results in pieces (one per process): each piece holds its cells' nodes and values, exactly;
// the .pvtu lists the pieces and declares every array; the series' .pvd lists the .pvtu; a
// restart drops the pieces of later steps; the file names are recognised as the series'.
#include "mortise/output/pvtu_writer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <map>

#include "mortise/base/error.h"
#include "mortise/mesh/box_generator.h"
#include "mortise/output/pvd_writer.h"
#include "support/mesh_fixtures.h"
#include "support/vtu_reader.h"

namespace mortise::output {
namespace {

using ::testing::HasSubstr;

mesh::Mesh box() {
  mesh::BoxSpec spec;
  spec.divisions = {4, 3, 2};
  spec.type = fem::CellType::hex8;
  return mesh::generate_box(spec);
}

/// Cells split into two pieces by the cell's x-index parity (pieces need not be connected).
std::vector<mesh::SubMesh> two_pieces(const mesh::Mesh& m) {
  std::vector<Index> even, odd;
  for (Index c = 0; c < m.n_cells(); ++c) (c % 2 == 0 ? even : odd).push_back(c);
  return {mesh::extract_cells(m, even), mesh::extract_cells(m, odd)};
}

std::string text_of(const std::filesystem::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(FieldRestriction, PointAndCellValuesOfThePiece) {
  const mesh::Mesh m = box();
  const std::vector<mesh::SubMesh> pieces = two_pieces(m);
  std::vector<double> u(3 * static_cast<std::size_t>(m.n_nodes()));
  for (std::size_t i = 0; i < u.size(); ++i) u[i] = 0.5 + static_cast<double>(i);
  std::vector<std::int32_t> id(static_cast<std::size_t>(m.n_cells()));
  for (std::size_t c = 0; c < id.size(); ++c) id[c] = static_cast<std::int32_t>(100 + c);
  const std::vector<Field> fields = {point_field("u", 3, u), cell_field("id", 1, id)};
  for (const mesh::SubMesh& piece : pieces) {
    FieldRestriction restriction(piece);
    const std::span<const Field> out = restriction.restrict(m, fields);
    ASSERT_EQ(out.size(), 2u);
    const auto& pu = std::get<std::span<const double>>(out[0].values);
    ASSERT_EQ(pu.size(), 3 * piece.nodes.size());
    for (std::size_t n = 0; n < piece.nodes.size(); ++n)
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(pu[3 * n + c], u[3 * static_cast<std::size_t>(piece.nodes[n]) + c]);
    const auto& pid = std::get<std::span<const std::int32_t>>(out[1].values);
    ASSERT_EQ(pid.size(), piece.cells.size());
    for (std::size_t k = 0; k < piece.cells.size(); ++k) EXPECT_EQ(pid[k], 100 + piece.cells[k]);
  }
  // A field that does not fit the whole mesh is refused.
  FieldRestriction restriction(pieces[0]);
  const std::vector<double> short_u(5);
  const std::vector<Field> bad = {point_field("u", 3, short_u)};
  EXPECT_THROW(restriction.restrict(m, bad), Error);
}

TEST(VtuSeriesWriter, PiecesWithTheirPvtuAndCollection) {
  const mesh::Mesh m = box();
  const std::vector<mesh::SubMesh> pieces = two_pieces(m);
  const auto dir = fixtures::temp_dir() / "pieces";
  std::filesystem::remove_all(dir);
  // The two processes' writers, here in one process: piece 1 writes first (process 0 lists the
  // pieces once all are on disk; here the order stands in for the barrier).
  int synchronised = 0;
  const auto sync = [&](bool written) {
    EXPECT_TRUE(written);
    ++synchronised;
  };
  VtuSeriesWriter p1(dir, "results", {}, VtuPieces{1, 2, &pieces[1], sync});
  VtuSeriesWriter p0(dir, "results", {}, VtuPieces{0, 2, &pieces[0], sync});
  std::vector<double> u(3 * static_cast<std::size_t>(m.n_nodes()));
  for (int step = 0; step < 3; ++step) {
    for (std::size_t i = 0; i < u.size(); ++i) u[i] = step + 0.25 * static_cast<double>(i);
    const std::vector<Field> fields = {point_field("u", 3, u)};
    EXPECT_EQ(p1.write_step(0.5 * step, m, fields).filename(),
              fmt::format("results_{:06d}_p1.vtu", step));
    EXPECT_EQ(p0.write_step(0.5 * step, m, fields).filename(),
              fmt::format("results_{:06d}_p0.vtu", step));
    // Every node's displacement, read back from the pieces by its coordinates, is u (shared
    // nodes are in both pieces, with the same value).
    std::map<std::array<double, 3>, std::array<double, 3>> by_point;
    Index cells = 0;
    for (int k = 0; k < 2; ++k) {
      const VtuFile f = read_vtu(dir / fmt::format("results_{:06d}_p{}.vtu", step, k));
      cells += f.n_cells();
      const VtuArray* pu = f.find_point_array("u");
      ASSERT_NE(pu, nullptr);
      const VtuArray* process = f.find_cell_array("process");
      ASSERT_NE(process, nullptr);
      for (std::int64_t p : process->int_values) EXPECT_EQ(p, k);
      for (Index n = 0; n < f.n_points(); ++n) {
        const std::array<double, 3> x = {f.points[3 * n], f.points[3 * n + 1], f.points[3 * n + 2]};
        const std::array<double, 3> v = {pu->values[3 * n], pu->values[3 * n + 1],
                                         pu->values[3 * n + 2]};
        const auto [it, inserted] = by_point.emplace(x, v);
        if (!inserted) {
          EXPECT_EQ(it->second, v);
        }
      }
    }
    EXPECT_EQ(cells, m.n_cells());
    ASSERT_EQ(static_cast<Index>(by_point.size()), m.n_nodes());
    for (Index n = 0; n < m.n_nodes(); ++n) {
      const auto x = m.node(n);
      const auto& v = by_point.at({x.x(), x.y(), x.z()});
      for (int c = 0; c < 3; ++c) EXPECT_EQ(v[c], u[3 * static_cast<std::size_t>(n) + c]);
    }
    const std::string pvtu = text_of(dir / fmt::format("results_{:06d}.pvtu", step));
    EXPECT_THAT(pvtu, HasSubstr("<PUnstructuredGrid GhostLevel=\"0\">"));
    EXPECT_THAT(pvtu,
                HasSubstr("<PDataArray type=\"Float64\" Name=\"u\" NumberOfComponents=\"3\""));
    EXPECT_THAT(pvtu, HasSubstr("<PDataArray type=\"Int32\" Name=\"process\"/>"));
    EXPECT_THAT(pvtu, HasSubstr(fmt::format("<Piece Source=\"results_{:06d}_p0.vtu\"/>", step)));
    EXPECT_THAT(pvtu, HasSubstr(fmt::format("<Piece Source=\"results_{:06d}_p1.vtu\"/>", step)));
  }
  EXPECT_EQ(synchronised, 6);
  const std::vector<PvdEntry> entries = read_pvd(dir / "results.pvd");
  ASSERT_EQ(entries.size(), 3u);
  EXPECT_EQ(entries[2].file, "results_000002.pvtu");
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_TRUE(is_series_file(e.path().filename().string(), "results")) << e.path();

  // A restart at t = 0.5 keeps steps 0 and 1 (their pieces too) and removes step 2's files;
  // piece 1's writer continues the numbering without touching the collection.
  VtuSeriesWriter r0(dir, "results", {}, 0.5, VtuPieces{0, 2, &pieces[0], sync});
  VtuSeriesWriter r1(dir, "results", {}, 0.5, VtuPieces{1, 2, &pieces[1], sync});
  EXPECT_EQ(read_pvd(dir / "results.pvd").size(), 2u);
  for (const char* gone : {"results_000002.pvtu", "results_000002_p0.vtu", "results_000002_p1.vtu"})
    EXPECT_FALSE(std::filesystem::exists(dir / gone)) << gone;
  for (const char* kept : {"results_000001.pvtu", "results_000001_p0.vtu", "results_000001_p1.vtu"})
    EXPECT_TRUE(std::filesystem::exists(dir / kept)) << kept;
  const std::vector<Field> fields = {point_field("u", 3, u)};
  EXPECT_EQ(r1.write_step(1.0, m, fields).filename(), "results_000002_p1.vtu");
  EXPECT_EQ(r0.write_step(1.0, m, fields).filename(), "results_000002_p0.vtu");
  EXPECT_EQ(read_pvd(dir / "results.pvd").size(), 3u);
}

TEST(VtuSeriesWriter, AFailedPieceIsReportedToTheSynchronisation) {
  const mesh::Mesh m = box();
  const std::vector<mesh::SubMesh> pieces = two_pieces(m);
  const auto dir = fixtures::temp_dir() / "failed_piece";
  std::filesystem::remove_all(dir);
  std::vector<bool> calls;
  VtuSeriesWriter p1(dir, "results", {},
                     VtuPieces{1, 2, &pieces[1], [&](bool written) { calls.push_back(written); }});
  const std::vector<double> wrong(7);  // not 3 per node: writing the piece fails
  const std::vector<Field> fields = {point_field("u", 3, wrong)};
  EXPECT_THROW(p1.write_step(0.0, m, fields), Error);
  EXPECT_EQ(calls, std::vector<bool>{false});  // told, so that the other processes stop too
}

TEST(SeriesFileNames, PiecesAndPvtu) {
  for (const char* name : {"results_000000.pvtu", "results_000012_p0.vtu", "results_000012_p17.vtu",
                           "results_000001.pvtu.tmp", "results_000003_p2.vtu.tmp"})
    EXPECT_TRUE(is_series_file(name, "results")) << name;
  for (const char* name :
       {"results_00001.pvtu", "results_000001_p.vtu", "results_000001_px.vtu",
        "results_000001_p1.pvtu", "results_p1.vtu", "results_000001_q1.vtu", "results.pvtu"})
    EXPECT_FALSE(is_series_file(name, "results")) << name;
}

}  // namespace
}  // namespace mortise::output
