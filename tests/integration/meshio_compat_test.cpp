// Every kind of file Mortise writes opens in meshio (Debian's python3-meshio 5.0, the reader
// Python users reach for), with the same arrays as Mortise's own readers: the volume series, the
// pieces of a run on two processes, an interface's surface series, and the Exodus file (meshio
// reads its first time only). Before, every results_*.vtu was refused ("Illegal data type
// 'String'": the block and body names in FieldData).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include <unistd.h>

#include "mortise/output/exodus_readback.h"
#include "support/vtu_reader.h"

namespace mortise {
namespace {

namespace fs = std::filesystem;

const fs::path source_dir = MORTISE_SOURCE_DIR;

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("mortise_meshio_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

int shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

bool have_meshio() {
  return shell("/usr/bin/python3 -c 'import meshio, netCDF4' > /dev/null 2>&1") == 0;
}

/// What meshio reads from `file` (tests/integration/meshio_arrays.py).
nlohmann::json meshio_read(const fs::path& file) {
  const fs::path out = file.string() + ".meshio.json";
  const int code =
      shell("/usr/bin/python3 " + (source_dir / "tests/integration/meshio_arrays.py").string() +
            " " + file.string() + " > " + out.string() + " 2> " + out.string() + ".err");
  std::ifstream err(out.string() + ".err");
  std::stringstream message;
  message << err.rdbuf();
  EXPECT_EQ(code, 0) << message.str();
  if (code != 0) return {};
  std::ifstream in(out);
  return nlohmann::json::parse(in);
}

/// meshio's values (null for NaN) against Mortise's, exactly.
template <typename T>
void expect_same(const nlohmann::json& theirs, const std::vector<T>& ours,
                 const std::string& what) {
  ASSERT_EQ(theirs.size(), ours.size()) << what;
  for (std::size_t i = 0; i < ours.size(); ++i) {
    const double v = static_cast<double>(ours[i]);
    if (std::isnan(v))
      EXPECT_TRUE(theirs[i].is_null()) << what << "[" << i << "]";
    else
      EXPECT_EQ(theirs[i].get<double>(), v) << what << "[" << i << "]";
  }
}

void expect_vtu_matches(const fs::path& file) {
  SCOPED_TRACE(file.string());
  const nlohmann::json m = meshio_read(file);
  ASSERT_FALSE(m.is_null());
  const output::VtuFile v = output::read_vtu(file);
  expect_same(m["points"], v.points, "points");
  EXPECT_EQ(m["n_cells"].get<Index>(), v.n_cells());
  ASSERT_EQ(m["point_data"].size(), v.point_data.size());
  for (const output::VtuArray& a : v.point_data) {
    ASSERT_TRUE(m["point_data"].contains(a.name)) << a.name;
    if (a.is_integer)
      expect_same(m["point_data"][a.name], a.int_values, a.name);
    else
      expect_same(m["point_data"][a.name], a.values, a.name);
  }
  ASSERT_EQ(m["cell_data"].size(), v.cell_data.size());
  for (const output::VtuArray& a : v.cell_data) {
    ASSERT_TRUE(m["cell_data"].contains(a.name)) << a.name;
    if (a.is_integer)
      expect_same(m["cell_data"][a.name], a.int_values, a.name);
    else
      expect_same(m["cell_data"][a.name], a.values, a.name);
  }
}

/// A punch on a block with Exodus output besides the VTU series.
fs::path input(const fs::path& dir) {
  const fs::path path = dir / "punch.yaml";
  std::ofstream(path) << R"(mesh:
  - name: base
    box: {min: [0, 0, 0], max: [2, 2, 1], divisions: [4, 4, 2], element: hex8}
  - name: punch
    box: {min: [0.5, 0.5, 1], max: [1.5, 1.5, 1.5], divisions: [3, 3, 2], element: hex20}
materials:
  stiff: {model: neo_hooke, E: 1000, nu: 0.3}
  soft: {model: neo_hooke, E: 10, nu: 0.3}
bodies:
  base: {blocks: [base.box], material: stiff}
  punch: {blocks: [punch.box], material: soft}
boundary_conditions:
  - {set: base.zmin, components: [x, y, z], value: 0}
  - {set: punch.zmax, components: [x, y], value: 0}
  - {set: punch.zmax, components: [z], value: -0.01}
interfaces:
  - {name: contact, type: contact, slave: punch.zmin, master: base.zmax, formulation: mortar}
steps: {n_steps: 2}
output: {vtu: true, exodus: true}
)";
  return path;
}

TEST(MeshioCompat, ReadsEveryKindOfResultFileWithMortisesArrays) {
  if (!have_meshio()) GTEST_SKIP() << "no python3-meshio / python3-netcdf4 (scripts/setup.sh)";
  const fs::path dir = scratch("serial");
  ASSERT_EQ(shell(std::string(MORTISE_BINARY) + " run " + input(dir).string() + " -q -o " +
                  (dir / "out").string()),
            0);
  expect_vtu_matches(dir / "out/results_000000.vtu");  // t = 0
  expect_vtu_matches(dir / "out/results_000002.vtu");  // the last step
  expect_vtu_matches(dir / "out/interface_contact_000002.vtu");
  // Exodus: meshio reads the first stored time (t = 0) of every nodal variable.
  const fs::path exo = dir / "out/results.exo";
  const nlohmann::json m = meshio_read(exo);
  ASSERT_FALSE(m.is_null());
  ASSERT_GT(m["point_data"].size(), 0u);
  for (const auto& [name, values] : m["point_data"].items())
    expect_same(values, output::read_exodus_field(exo, output::FieldAssociation::point, name, 1, 1),
                name);
  for (const auto& [name, values] : m["cell_data"].items())
    expect_same(values, output::read_exodus_field(exo, output::FieldAssociation::cell, name, 1, 1),
                name);
}

TEST(MeshioCompat, ReadsThePiecesOfARunOnTwoProcesses) {
  if (!have_meshio()) GTEST_SKIP() << "no python3-meshio / python3-netcdf4 (scripts/setup.sh)";
  if (shell("command -v mpirun > /dev/null 2>&1") != 0) GTEST_SKIP() << "no mpirun";
  const fs::path dir = scratch("pieces");
  ASSERT_EQ(shell("env ASAN_OPTIONS=${ASAN_OPTIONS}:fast_unwind_on_malloc=0 mpirun "
                  "--allow-run-as-root --oversubscribe -np 2 " +
                  std::string(MORTISE_BINARY) + " run " + input(dir).string() + " -q -o " +
                  (dir / "out").string() + " > " + (dir / "log").string() + " 2>&1"),
            0);
  int pieces = 0;
  for (const auto& entry : fs::directory_iterator(dir / "out"))
    if (entry.path().extension() == ".vtu" &&
        entry.path().filename().string().find("_p") != std::string::npos) {
      expect_vtu_matches(entry.path());
      ++pieces;
    }
  EXPECT_EQ(pieces, 2 * 3);  // two pieces of t = 0 and of each step
}

}  // namespace
}  // namespace mortise
