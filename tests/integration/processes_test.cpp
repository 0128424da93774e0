// Runs on several MPI processes (mpirun -np 2 and 3, oversubscribed on this 2-core machine):
// the examples pass their checks with the distributed PETSc solvers, their results agree with
// the one-process run to 1e-10, summary.json (written by process 0) says how many processes ran,
// the VTU results are in one piece per process (a .pvtu per step) that together hold the
// one-process result; a restart on another process count, and more processes than cells, are
// refused with a clear message.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "mortise/solver/linear_solver.h"
#include "support/vtu_reader.h"

namespace mortise {
namespace {

namespace fs = std::filesystem;

const fs::path source_dir = MORTISE_SOURCE_DIR;

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("mortise_processes_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

bool have_mpirun() {
  return std::system("command -v mpirun > /dev/null 2>&1") == 0;
}

/// `mortise run input -o out [extra]` on `processes` MPI processes (1: without mpirun); the exit
/// code.
int run(const fs::path& input, const fs::path& out, int processes, const std::string& extra = "") {
  // Under ASan the slow unwinder keeps Open MPI's start-up allocations attributable to its
  // libraries (suppressed in .ci/lsan.supp; examples_petsc_test.cpp says why).
  std::string command = "env ASAN_OPTIONS=${ASAN_OPTIONS}:fast_unwind_on_malloc=0 ";
  if (processes > 1)
    command += "mpirun --allow-run-as-root --oversubscribe -np " + std::to_string(processes) + " ";
  command += std::string(MORTISE_BINARY) + " run " + input.string() + " -o " + out.string() + " " +
             extra + " > " + (out.string() + ".log") + " 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// The example's input with solver.linear replaced (and, if `solution` is not empty, every
/// interface's `solution`), written next to the outputs.
fs::path with_linear_solver(const std::string& example, const std::string& linear,
                            const fs::path& dir, const std::string& solution = "",
                            const std::string& formulation = "") {
  YAML::Node root = YAML::LoadFile((source_dir / "examples" / example).string());
  root["solver"]["linear"] = linear;
  if (!solution.empty())
    for (YAML::Node interface : root["interfaces"]) interface["solution"] = solution;
  if (!formulation.empty())
    for (YAML::Node interface : root["interfaces"]) interface["formulation"] = formulation;
  const fs::path path = dir / (fs::path(example).stem().string() + "_" + linear + ".yaml");
  std::ofstream(path) << YAML::Dump(root) << '\n';
  // Mesh files are named relative to the input: copy the example's along.
  for (const auto& entry :
       fs::directory_iterator((source_dir / "examples" / example).parent_path()))
    if (const auto ext = entry.path().extension(); ext == ".geo" || ext == ".msh" || ext == ".exo")
      fs::copy_file(entry.path(), dir / entry.path().filename(),
                    fs::copy_options::overwrite_existing);
  return path;
}

/// The column names of globals.csv.
std::vector<std::string> globals_header(const fs::path& out) {
  std::ifstream in(out / "globals.csv");
  std::string line, cell;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream ss(line);
  while (std::getline(ss, cell, ',')) names.push_back(cell);
  return names;
}

/// A column's quantity: its name without the component suffix (_x, _y, _z), so that a vector's
/// components share one scale.
std::string quantity(const std::string& column) {
  const auto n = column.size();
  if (n > 2 && column[n - 2] == '_' &&
      (column[n - 1] == 'x' || column[n - 1] == 'y' || column[n - 1] == 'z'))
    return column.substr(0, n - 2);
  return column;
}

/// The rows of globals.csv (one per step; every column a number).
std::vector<std::vector<double>> globals(const fs::path& out) {
  std::ifstream in(out / "globals.csv");
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

std::string text_of(const fs::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The point array `name` of the last step of a run, per node coordinate: from results_<n>.vtu
/// of one process, or from every piece of results_<n>.pvtu.
std::map<std::array<double, 3>, std::vector<double>> last_step(const fs::path& out,
                                                               const std::string& name,
                                                               int pieces) {
  const auto entries_text = text_of(out / "results.pvd");
  const std::size_t at = entries_text.rfind("file=\"");
  const std::size_t end = entries_text.find('"', at + 6);
  const std::string file = entries_text.substr(at + 6, end - at - 6);
  std::vector<fs::path> files;
  if (pieces == 1) {
    files.push_back(out / file);
  } else {
    EXPECT_EQ(fs::path(file).extension(), ".pvtu");
    const std::string stem = fs::path(file).stem().string();
    for (int k = 0; k < pieces; ++k)
      files.push_back(out / (stem + "_p" + std::to_string(k) + ".vtu"));
    EXPECT_FALSE(fs::exists(out / (stem + "_p" + std::to_string(pieces) + ".vtu")));
  }
  std::map<std::array<double, 3>, std::vector<double>> values;
  for (const fs::path& f : files) {
    const output::VtuFile vtu = output::read_vtu(f);
    const output::VtuArray* a = vtu.find_point_array(name);
    if (!a) {
      ADD_FAILURE() << f << " has no " << name;
      continue;
    }
    const auto nc = static_cast<std::size_t>(a->n_components);
    for (Index n = 0; n < vtu.n_points(); ++n) {
      const std::size_t i = static_cast<std::size_t>(n);
      values[{vtu.points[3 * i], vtu.points[3 * i + 1], vtu.points[3 * i + 2]}] =
          std::vector<double>(a->values.begin() + static_cast<std::ptrdiff_t>(nc * i),
                              a->values.begin() + static_cast<std::ptrdiff_t>(nc * (i + 1)));
    }
  }
  return values;
}

nlohmann::json summary(const fs::path& out) {
  std::ifstream in(out / "summary.json");
  return nlohmann::json::parse(in);
}

/// The point field `name` of the last step in the pieces written by `processes` processes
/// equals the one-process run's at every node, to 1e-10 of its largest magnitude.
void expect_pieces_match(const fs::path& serial_out, const fs::path& out, int processes,
                         const std::string& name) {
  const auto serial = last_step(serial_out, name, 1);
  const auto pieces = last_step(out, name, processes);
  EXPECT_EQ(pieces.size(), serial.size()) << name;
  double largest = 0;
  for (const auto& [x, v] : serial)
    for (double value : v) largest = std::max(largest, std::abs(value));
  for (const auto& [x, v] : serial) {
    const auto it = pieces.find(x);
    ASSERT_NE(it, pieces.end()) << "a node is in no piece";
    ASSERT_EQ(it->second.size(), v.size()) << name;
    for (std::size_t i = 0; i < v.size(); ++i)
      EXPECT_LE(std::abs(it->second[i] - v[i]), 1e-10 * largest)
          << processes << " processes, " << name;
  }
}

struct Case {
  const char* example;
  const char* linear;
  const char* solution = "";     ///< every interface's `solution`, if not empty
  const char* formulation = "";  ///< every interface's `formulation`, if not empty
};

class Processes : public ::testing::TestWithParam<Case> {};

TEST_P(Processes, AgreeWithOneProcessAndPassTheChecks) {
  if (!solver::petsc_available()) GTEST_SKIP() << "this build has no PETSc";
  if (!have_mpirun()) GTEST_SKIP() << "no mpirun";
  const Case c = GetParam();
  const fs::path dir = scratch(fs::path(c.example).stem().string() + "_" + c.linear);
  const fs::path input = with_linear_solver(c.example, c.linear, dir, c.solution, c.formulation);
  ASSERT_EQ(run(input, dir / "np1", 1), 0) << "one process failed; log in " << dir;
  const auto reference = globals(dir / "np1");
  ASSERT_FALSE(reference.empty());
  for (int processes : {2, 3}) {
    const fs::path out = dir / ("np" + std::to_string(processes));
    EXPECT_EQ(run(input, out, processes), 0)
        << processes << " processes: a check failed or the run stopped; see " << out << ".log";
    const nlohmann::json s = summary(out);
    EXPECT_EQ(s["status"], "ok");
    EXPECT_EQ(s["processes"], processes);
    EXPECT_EQ(s["parallel"]["processes"], processes);
    // With a PETSc solver every model is assembled distributed (interfaces included: each
    // process completes its rows of the condensed or saddle-point system).
    EXPECT_EQ(s["parallel"]["assembly"], "distributed");
    EXPECT_EQ(s["parallel"]["linear_solve"], "distributed");
    ASSERT_EQ(s["parallel"]["peak_memory_mb"].size(), static_cast<std::size_t>(processes));
    for (const auto& mb : s["parallel"]["peak_memory_mb"]) EXPECT_GT(mb.get<double>(), 0.0);
    // Ties and contact: each process integrates its share of the slave faces (a contact
    // interface's step entry has its active-set history, a tie's its largest jump).
    bool contact = false, tie = false;
    const nlohmann::json& last = s["steps"].back();
    for (const auto& i : last.value("interfaces", nlohmann::json::array())) {
      contact = contact || i.contains("active_set_per_iteration");
      tie = tie || i.contains("max_jump");
    }
    const nlohmann::json shared = s["parallel"].value("interfaces", nlohmann::json::object());
    EXPECT_EQ(shared.value("contact_integration", "none"), contact ? "distributed" : "none")
        << s["parallel"];
    EXPECT_EQ(shared.value("tying_integration", "none"), tie ? "distributed" : "none")
        << s["parallel"];
    for (const auto& check : s["checks"]) EXPECT_TRUE(check["passed"].get<bool>()) << check;
    // Every global value of every step (reactions, contact forces, active-set sizes) as on one
    // process, to 1e-10 of the largest magnitude of its quantity (all components, all steps);
    // quantities that are zero to round-off (the reactions on a loaded face, the forces on a
    // tie across which nothing is transmitted, the penetration of an exact patch test) to
    // 1e-13 of the largest global value of the run, or 1e-12.
    const auto rows = globals(out);
    const auto names = globals_header(out);
    ASSERT_EQ(rows.size(), reference.size());
    ASSERT_EQ(names.size(), reference.front().size());
    double table_max = 0;
    for (const auto& r : reference)
      for (double v : r) table_max = std::max(table_max, std::abs(v));
    for (std::size_t col = 0; col < reference.front().size(); ++col) {
      double scale = 0;
      for (std::size_t other = 0; other < names.size(); ++other)
        if (quantity(names[other]) == quantity(names[col]))
          for (const auto& r : reference) scale = std::max(scale, std::abs(r[other]));
      // The imbalance of loads and reactions is round-off of the forces, of Newton's last
      // iterate and of the summation order: small on both, not equal.
      const bool imbalance = names[col] == "imbalance";
      for (std::size_t k = 0; k < rows.size(); ++k) {
        ASSERT_EQ(rows[k].size(), reference[k].size());
        EXPECT_LE(std::abs(rows[k][col] - reference[k][col]),
                  imbalance ? 1e-10 * table_max : 1e-10 * scale + 1e-13 * table_max + 1e-12)
            << processes << " processes, step row " << k << ", " << names[col];
      }
    }
    // The pieces of the last step hold every node once or more, with the one-process
    // displacement to 1e-10 of the largest; the recovered nodal stresses too (their point
    // values computed distributed, each cell on one process, and summed).
    expect_pieces_match(dir / "np1", out, processes, "displacement");
    if (!last_step(dir / "np1", "cauchy_stress", 1).empty())
      expect_pieces_match(dir / "np1", out, processes, "cauchy_stress");
    // Process 0 wrote the log, and says how many processes ran.
    std::ifstream log_file(out / "mortise.log");
    const std::string log_text((std::istreambuf_iterator<char>(log_file)),
                               std::istreambuf_iterator<char>());
    EXPECT_THAT(log_text, ::testing::HasSubstr(std::to_string(processes) + " MPI processes"));
  }
}

TEST(ProcessesRestart, OnTheSameCountContinuesOnAnotherIsRefused) {
  if (!solver::petsc_available()) GTEST_SKIP() << "this build has no PETSc";
  if (!have_mpirun()) GTEST_SKIP() << "no mpirun";
  const fs::path dir = scratch("restart");
  const fs::path input = source_dir / "examples/cantilever/cantilever.yaml";
  const fs::path out = dir / "out";
  // Two processes stop after step 1 (as if interrupted), its pieces and restart file written.
  EXPECT_EQ(run(input, out, 2, "--stop-after-step 1"), 130) << text_of(out.string() + ".log");
  EXPECT_TRUE(fs::exists(out / "results_000001_p1.vtu"));
  EXPECT_FALSE(fs::exists(out / "results_000002.pvtu"));
  // One process cannot continue a series written in two pieces: exit 3, and it says why.
  EXPECT_EQ(run(input, out, 1, "--restart"), 3);
  EXPECT_THAT(text_of(out.string() + ".log"),
              ::testing::HasSubstr("the stored run's VTU results are in 2 piece(s), one per "
                                   "process: restart it on 2 process(es) (mpirun -np 2)"));
  // Two processes do, and end where the uninterrupted one-process run ends.
  EXPECT_EQ(run(input, out, 2, "--restart"), 0) << text_of(out.string() + ".log");
  EXPECT_TRUE(fs::exists(out / "results_000002_p1.vtu"));
  ASSERT_EQ(run(input, dir / "np1", 1), 0);
  const auto serial = last_step(dir / "np1", "displacement", 1);
  const auto pieces = last_step(out, "displacement", 2);
  ASSERT_EQ(pieces.size(), serial.size());
  for (const auto& [x, v] : serial)
    for (std::size_t c = 0; c < v.size(); ++c)
      EXPECT_NEAR(pieces.at(x)[c], v[c], 1e-12) << "restarted run differs";
}

TEST(ProcessesDistributedAssembly, AnElementInvertedOnOneProcessCutsBackOnAll) {
  if (!solver::petsc_available()) GTEST_SKIP() << "this build has no PETSc";
  if (!have_mpirun()) GTEST_SKIP() << "no mpirun";
  // The cantilever under 1500 times its load in one step: Newton inverts a cell (in one
  // process's part of the mesh) and the step is cut back; the distributed assembly must fail on
  // every process alike, with that cell's message, and go on as one process does.
  const fs::path dir = scratch("inverted");
  YAML::Node root = YAML::LoadFile((source_dir / "examples/cantilever/cantilever.yaml").string());
  root["loads"][0]["vector"] = std::vector<double>{0, 0, -1500};
  root["steps"]["n_steps"] = 1;
  root["steps"]["max_cutbacks"] = 4;
  root["solver"]["linear"] = "mumps";
  root["checks"] = YAML::Node(YAML::NodeType::Sequence);
  const fs::path input = dir / "inverting.yaml";
  std::ofstream(input) << YAML::Dump(root) << '\n';
  ASSERT_EQ(run(input, dir / "np1", 1), 0) << text_of(dir.string() + "/np1.log");
  const nlohmann::json reference = summary(dir / "np1");
  ASSERT_GE(reference["cutbacks"].size(), 1u);
  const auto serial = last_step(dir / "np1", "displacement", 1);
  for (int processes : {2, 3}) {
    const fs::path out = dir / ("np" + std::to_string(processes));
    ASSERT_EQ(run(input, out, processes), 0) << text_of(out.string() + ".log");
    const std::string log = text_of(out.string() + ".log");
    EXPECT_THAT(log, ::testing::HasSubstr("distributed assembly"));
    const nlohmann::json s = summary(out);
    EXPECT_EQ(s["parallel"]["assembly"], "distributed");
    EXPECT_EQ(s["parallel"]["linear_solve"], "distributed");
    ASSERT_EQ(s["parallel"]["peak_memory_mb"].size(), static_cast<std::size_t>(processes));
    for (const auto& mb : s["parallel"]["peak_memory_mb"]) EXPECT_GT(mb.get<double>(), 0.0);
    ASSERT_EQ(s["parallel"]["cells_per_process"].size(), static_cast<std::size_t>(processes));
    Index cells = 0;
    for (const auto& c : s["parallel"]["cells_per_process"]) cells += c.get<Index>();
    EXPECT_EQ(cells, 80);  // the cantilever's 20 x 2 x 2
    ASSERT_EQ(s["cutbacks"].size(), reference["cutbacks"].size());
    EXPECT_EQ(s["cutbacks"][0]["reason"], reference["cutbacks"][0]["reason"]);
    ASSERT_EQ(s["steps"].size(), reference["steps"].size());
    for (std::size_t k = 0; k < s["steps"].size(); ++k)
      EXPECT_EQ(s["steps"][k]["iterations"].size(), reference["steps"][k]["iterations"].size());
    const auto pieces = last_step(out, "displacement", processes);
    double largest = 0;
    for (const auto& [x, v] : serial)
      for (double value : v) largest = std::max(largest, std::abs(value));
    ASSERT_EQ(pieces.size(), serial.size());
    for (const auto& [x, v] : serial)
      for (std::size_t i = 0; i < v.size(); ++i)
        EXPECT_LE(std::abs(pieces.at(x)[i] - v[i]), 1e-10 * largest) << processes;
  }
}

TEST(ProcessesOutput, ExodusOnlyIsWrittenOnceAndEveryProcessComputesItsShareOfTheStresses) {
  if (!solver::petsc_available()) GTEST_SKIP() << "this build has no PETSc";
  if (!have_mpirun()) GTEST_SKIP() << "no mpirun";
  // Without VTU only process 0 writes a file, but the stresses are computed by all (each its
  // cells): every process must take part in producing the fields, or the run would hang.
  const fs::path dir = scratch("exodus_only");
  YAML::Node root = YAML::LoadFile((source_dir / "examples/cantilever/cantilever.yaml").string());
  root["solver"]["linear"] = "mumps";
  root["output"]["vtu"] = false;
  root["output"]["exodus"] = true;
  const fs::path input = dir / "cantilever_exodus.yaml";
  std::ofstream(input) << YAML::Dump(root) << '\n';
  ASSERT_EQ(run(input, dir / "np2", 2), 0) << "see " << dir / "np2.log";
  EXPECT_TRUE(fs::exists(dir / "np2" / "results.exo"));
  for (const auto& entry : fs::directory_iterator(dir / "np2"))
    EXPECT_NE(entry.path().extension(), ".vtu") << entry.path();
  EXPECT_EQ(summary(dir / "np2")["status"], "ok");
}

TEST(ProcessesOutput, APieceOneProcessCannotWriteStopsAll) {
  if (!solver::petsc_available()) GTEST_SKIP() << "this build has no PETSc";
  if (!have_mpirun()) GTEST_SKIP() << "no mpirun";
  // A directory where process 1's piece of step 1 goes: only process 1 fails to write, and
  // every process must stop (exit 4) rather than wait for it; the earlier frame stays.
  const fs::path dir = scratch("piece_fails");
  const fs::path out = dir / "out";
  fs::create_directories(out / "results_000001_p1.vtu");
  EXPECT_EQ(run(source_dir / "examples/cantilever/cantilever.yaml", out, 2), 4);
  const nlohmann::json s = summary(out);
  EXPECT_EQ(s["status"], "output_failed");
  EXPECT_THAT(s["failure"].get<std::string>(), ::testing::HasSubstr("another process failed"));
  EXPECT_TRUE(fs::exists(out / "results_000000.pvtu"));
  EXPECT_TRUE(fs::exists(out / "results_000000_p1.vtu"));
  EXPECT_FALSE(fs::exists(out / "results_000001.pvtu"));
}

TEST(ProcessesPartition, MoreProcessesThanCellsIsAClearError) {
  if (!solver::petsc_available()) GTEST_SKIP() << "this build has no PETSc";
  if (!have_mpirun()) GTEST_SKIP() << "no mpirun";
  const fs::path dir = scratch("empty_partition");
  YAML::Node root = YAML::LoadFile((source_dir / "examples/cantilever/cantilever.yaml").string());
  root["mesh"][0]["box"]["divisions"] = std::vector<int>{2, 1, 1};
  root["checks"] = YAML::Node(YAML::NodeType::Sequence);
  const fs::path input = dir / "two_cells.yaml";
  std::ofstream(input) << YAML::Dump(root) << '\n';
  EXPECT_EQ(run(input, dir / "np2", 2), 0) << text_of(dir.string() + "/np2.log");
  EXPECT_EQ(run(input, dir / "np3", 3), 3);
  EXPECT_THAT(text_of(dir.string() + "/np3.log"),
              ::testing::HasSubstr("the mesh partition leaves process 1 of 3 without cells (the "
                                   "mesh has 2 cells): run on fewer processes"));
}

INSTANTIATE_TEST_SUITE_P(
    Examples, Processes,
    ::testing::Values(Case{"cantilever/cantilever.yaml", "gamg"},
                      Case{"cantilever/cantilever.yaml", "mumps"},
                      Case{"uniaxial_tension_svk/uniaxial_tension_svk.yaml", "mumps"},
                      Case{"uniaxial_compression_neohooke/"
                           "uniaxial_compression_neohooke.yaml",
                           "gamg"},
                      Case{"gmsh_uniaxial/gmsh_uniaxial.yaml", "mumps"},
                      Case{"meshtying_patch/meshtying_patch_hex8.yaml", "mumps"},
                      Case{"meshtying_patch/meshtying_patch_hex8.yaml", "mumps", "saddle_point"},
                      Case{"contact_patch/contact_patch_hex8.yaml", "hypre"},
                      Case{"contact_patch/contact_patch_hex8.yaml", "mumps"},
                      // GMRES + GAMG on the condensed system with point, line and surface
                      // multipliers (the default before issue 25). With mortar, the default
                      // now, it does not converge in 1000 iterations on 2 processes (one
                      // process: about 350).
                      Case{"contact_patch/contact_patch_hex8.yaml", "gamg", "",
                           "point_line_surface"},
                      Case{"contact_patch/contact_patch_hex8_pls.yaml", "mumps"},
                      Case{"contact_patch/contact_patch_hex8_pls_saddle.yaml", "mumps"}),
    [](const ::testing::TestParamInfo<Case>& param_info) {
      std::string n =
          fs::path(param_info.param.example).stem().string() + "_" + param_info.param.linear;
      if (*param_info.param.solution) n += std::string("_") + param_info.param.solution;
      if (*param_info.param.formulation) n += std::string("_") + param_info.param.formulation;
      return n;
    });

}  // namespace
}  // namespace mortise
