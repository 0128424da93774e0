// What a new user meets on the command line: exit codes, usage errors, --help, the log (its
// details with -v, its copy in the output directory, its timings), cutback lines, re-running
// into a folder, the t = 0 frame, Ctrl-C, Gmsh meshes and threads.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "mortise/output/exodus_readback.h"
#include "mortise/output/pvd_writer.h"
#include "mortise/solver/linear_solver.h"
#include "support/vtu_reader.h"

namespace mortise {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

const fs::path source_dir = MORTISE_SOURCE_DIR;

/// A fresh directory per test and process (ctest runs tests concurrently).
fs::path scratch() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::temp_directory_path() / ("mortise_cli_" + std::to_string(::getpid())) /
                       (std::string(info->test_suite_name()) + "_" + info->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Outcome {
  int exit_code = -1;
  std::string out, err;
};

/// Runs `mortise <arguments>` in `dir`, stdout and stderr captured separately; `environment`:
/// "NAME=value ..." set for the command.
Outcome run_cli(const std::string& arguments, const fs::path& dir,
                const std::string& environment = {}) {
  static int call = 0;
  const fs::path out = dir / ("stdout_" + std::to_string(call) + ".txt");
  const fs::path err = dir / ("stderr_" + std::to_string(call++) + ".txt");
  const std::string command = (environment.empty() ? std::string() : "env " + environment + " ") +
                              std::string(MORTISE_BINARY) + " " + arguments + " > " + out.string() +
                              " 2> " + err.string();
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read(out), read(err)};
}

fs::path write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
  return p;
}

/// One neo-Hooke cube pressed on its top; `extra` is appended (steps, output, ...).
std::string cube_input(int divisions, const std::string& extra) {
  const std::string d = std::to_string(divisions);
  return "mesh:\n"
         "  - name: cube\n"
         "    box: {min: [0, 0, 0], max: [1, 1, 1], divisions: [" +
         d + ", " + d + ", " + d +
         "], element: hex8}\n"
         "materials:\n"
         "  m: {model: neo_hooke, E: 100, nu: 0.3}\n"
         "bodies:\n"
         "  cube: {blocks: [cube.box], material: m}\n"
         "boundary_conditions:\n"
         "  - {set: cube.zmin, components: [x, y, z], value: 0}\n" +
         extra;
}

const std::string gentle_load = "loads:\n  - {type: pressure, side_set: cube.zmax, value: 1}\n";
// An absurd pressure after t = 0.5 inverts the cell: cutbacks, then no convergence.
const std::string diverging_load =
    "loads:\n  - {type: pressure, side_set: cube.zmax, value: {table: [[0, 0], [0.5, 1], [1, "
    "1.0e6]]}}\n";

nlohmann::json summary_of(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  return nlohmann::json::parse(in);
}

TEST(CommandLine, UsageErrorsHaveOneExitCode) {
  const fs::path dir = scratch();
  const fs::path input = write(dir / "cube.yaml", cube_input(1, gentle_load));
  for (const std::string& arguments :
       {std::string(), std::string("run"), "run " + input.string() + " --bogus",
        std::string("frobnicate"), "run " + input.string() + " extra_argument",
        std::string("check")}) {
    const Outcome o = run_cli(arguments, dir);
    EXPECT_EQ(o.exit_code, 64) << "mortise " << arguments << "\n" << o.out << o.err;
    EXPECT_THAT(o.err, HasSubstr("error: ")) << arguments;
    EXPECT_THAT(o.err, HasSubstr("--help")) << arguments;
  }
}

TEST(CommandLine, OneProcessRunsThePetscSolvers) {
  const fs::path dir = scratch();
  const fs::path input =
      write(dir / "cube.yaml",
            cube_input(3, gentle_load + "solver: {linear: {type: gamg, rtol: 1e-10}}\n"));
  // One process, the GAMG-preconditioned CG (PETSc, MPI as a singleton). Under ASan the
  // program needs the slow unwinder to attribute Open MPI's start-up allocations
  // (examples_petsc_test.cpp says why). Several processes: processes_test.cpp.
  const std::string asan = "ASAN_OPTIONS=${ASAN_OPTIONS}:fast_unwind_on_malloc=0";
  const Outcome plain =
      run_cli("run " + input.string() + " -o " + (dir / "plain").string(), dir, asan);
  if (!solver::petsc_available()) {
    EXPECT_EQ(plain.exit_code, 3) << plain.err;
    EXPECT_THAT(plain.err, HasSubstr("needs PETSc"));
    // Started as several MPI processes (as mpirun -np 2 sets Open MPI's variable): no MPI here.
    const Outcome two = run_cli("run " + input.string() + " -o " + (dir / "two").string(), dir,
                                "OMPI_COMM_WORLD_SIZE=2");
    EXPECT_EQ(two.exit_code, 64) << two.err;
    EXPECT_THAT(two.err, HasSubstr("started as 2 MPI processes, but this build has no PETSc"));
    return;
  }
  EXPECT_EQ(plain.exit_code, 0) << plain.out << plain.err;
  const nlohmann::json summary = summary_of(dir / "plain");
  EXPECT_EQ(summary["steps"][0]["linear_solver"], "gamg");
  EXPECT_EQ(summary["processes"], 1);
  EXPECT_GT(summary["steps"][0]["iterations"][0]["krylov_iterations"].get<int>(), 0);
  EXPECT_THAT(plain.out, HasSubstr("krylov "));
}

TEST(CommandLine, AnOutputDirectoryThatCannotBeCreatedIsExit4) {
  const fs::path dir = scratch();
  const fs::path input = write(dir / "cube.yaml", cube_input(1, gentle_load));
  write(dir / "a_file", "not a directory");
  const Outcome o =
      run_cli("run " + input.string() + " -o " + (dir / "a_file" / "out").string(), dir);
  EXPECT_EQ(o.exit_code, 4) << o.out << o.err;
  EXPECT_THAT(o.err, HasSubstr("error: "));
  EXPECT_THAT(o.err, HasSubstr("a_file"));
}

TEST(CommandLine, HelpListsEveryExitCodeAndWhatVerbosePrints) {
  const fs::path dir = scratch();
  const Outcome help = run_cli("--help", dir);
  EXPECT_EQ(help.exit_code, 0);
  for (const char* code : {"  0 ", "  1 ", "  2 ", "  3 ", "  4 ", "  64 ", "  130 ", "143"})
    EXPECT_THAT(help.out, HasSubstr(code));
  EXPECT_THAT(help.out, HasSubstr("contact"));
  const Outcome run_help = run_cli("run --help", dir);
  EXPECT_EQ(run_help.exit_code, 0);
  EXPECT_THAT(run_help.out, HasSubstr("mortise.log"));
  EXPECT_THAT(run_help.out, HasSubstr("assembly time"));
  EXPECT_EQ(run_cli("--version", dir).exit_code, 0);
}

TEST(CommandLine, VerbosePrintsTimingsAndTheLogIsKeptWithTheResults) {
  const fs::path dir = scratch();
  const fs::path input =
      write(dir / "cube.yaml", cube_input(2, gentle_load + "steps: {end_time: 1, n_steps: 2}\n"));
  const Outcome normal = run_cli("run " + input.string() + " -o " + (dir / "normal").string(), dir);
  ASSERT_EQ(normal.exit_code, 0) << normal.out << normal.err;
  const Outcome verbose =
      run_cli("run -v " + input.string() + " -o " + (dir / "verbose").string(), dir);
  ASSERT_EQ(verbose.exit_code, 0) << verbose.out << verbose.err;
  for (const char* detail : {"      assembly ", "      linear solver: umfpack on 81 unknowns",
                             "nonzeros: factorisation ", "symbolic analysis", "  step   2 took "}) {
    EXPECT_THAT(verbose.out, HasSubstr(detail));
    EXPECT_THAT(normal.out, Not(HasSubstr(detail)));
  }
  // Every run ends with a timing summary, also in summary.json.
  for (const Outcome* o : {&normal, &verbose}) EXPECT_THAT(o->out, HasSubstr("timings: set-up "));
  const nlohmann::json summary = summary_of(dir / "normal");
  for (const char* key : {"setup", "assembly", "linear_solver", "output", "other", "total"})
    EXPECT_TRUE(summary["timings"].contains(key)) << key;
  EXPECT_GT(summary["timings"]["total"].get<double>(), 0.0);
  // The assembly's phases add up to it (timers inside and around InterfaceSystem::assemble).
  const nlohmann::json& assembly = summary["timings"]["assembly"];
  const double total = assembly["total"].get<double>();
  EXPECT_GT(total, 0.0);
  EXPECT_GT(assembly["solid"].get<double>(), 0.0);
  const double phases = assembly["solid"].get<double>() + assembly["interfaces"].get<double>() +
                        assembly["condensation"].get<double>();
  EXPECT_NEAR(phases, total, 0.1 * total + 5e-3);
  for (const char* key : {"factorisation", "symbolic", "numeric", "solve"})
    EXPECT_TRUE(summary["timings"]["linear_solver"].contains(key)) << key;
  EXPECT_GT(summary["timings"]["peak_memory_mb"].get<double>(), 1.0);
  EXPECT_GT(summary["steps"][0]["wall_seconds"].get<double>(), 0.0);
  for (const char* key :
       {"solid", "interfaces", "condensation", "symbolic", "numeric", "solve", "output"})
    EXPECT_TRUE(summary["steps"][0]["timings"].contains(key)) << key;
  // The log file holds what the terminal showed.
  EXPECT_EQ(read(dir / "normal" / "mortise.log"), normal.out + normal.err);
  EXPECT_EQ(read(dir / "verbose" / "mortise.log"), verbose.out + verbose.err);
  // With -q the terminal stays silent, the file still records the progress.
  const Outcome quiet =
      run_cli("run -q " + input.string() + " -o " + (dir / "quiet").string(), dir);
  EXPECT_EQ(quiet.out, "");
  EXPECT_THAT(read(dir / "quiet" / "mortise.log"), HasSubstr("converged in"));
  EXPECT_THAT(read(dir / "quiet" / "mortise.log"), HasSubstr("timings: "));
}

TEST(CommandLine, CutbacksAreLoggedAndAFatalStopIsAnError) {
  const fs::path dir = scratch();
  const fs::path input =
      write(dir / "diverge.yaml",
            cube_input(1, diverging_load + "steps: {end_time: 1, n_steps: 2, max_cutbacks: 2}\n"));
  const Outcome o = run_cli("run " + input.string() + " -o " + (dir / "out").string(), dir);
  EXPECT_EQ(o.exit_code, 2) << o.out << o.err;
  EXPECT_THAT(o.out, HasSubstr("cutback: step 2 from t = 0.5 to t = 1 failed: "));
  EXPECT_THAT(o.out, HasSubstr("inverted"));
  EXPECT_THAT(o.out, HasSubstr("increment 0.5 -> 0.25 (cutback 1 of at most 2)"));
  EXPECT_THAT(o.out, HasSubstr("increment 0.25 -> 0.125 (cutback 2 of at most 2)"));
  EXPECT_THAT(o.err,
              HasSubstr("error: run stopped: step 2 (to t = 0.625) failed after 2 cutback(s)"));
  EXPECT_THAT(o.err, Not(HasSubstr("warning: run stopped")));
  const nlohmann::json summary = summary_of(dir / "out");
  EXPECT_EQ(summary["status"], "not_converged");
  ASSERT_EQ(summary["cutbacks"].size(), 2u);
  EXPECT_EQ(summary["cutbacks"][1]["step"], 2);
  EXPECT_EQ(summary["cutbacks"][1]["new_increment"], 0.125);
}

TEST(CommandLine, EveryRunStartsWithAFrameAtTimeZero) {
  const fs::path dir = scratch();
  // Step 1 already fails: the output still holds the undeformed t = 0 frame.
  const std::string failing =
      "loads:\n  - {type: pressure, side_set: cube.zmax, value: 1.0e6}\n"
      "steps: {end_time: 1, n_steps: 1, max_cutbacks: 0}\noutput: {exodus: true}\n";
  const fs::path input = write(dir / "fail.yaml", cube_input(1, failing));
  const Outcome o = run_cli("run -q " + input.string() + " -o " + (dir / "fail").string(), dir);
  EXPECT_EQ(o.exit_code, 2) << o.err;
  const auto entries = output::read_pvd(dir / "fail" / "results.pvd");
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(entries[0].time, 0.0);
  const output::VtuFile frame = output::read_vtu(dir / "fail" / entries[0].file);
  const output::VtuArray* u = frame.find_point_array("displacement");
  ASSERT_NE(u, nullptr);
  for (double v : u->values) EXPECT_EQ(v, 0.0);
  ASSERT_NE(frame.find_cell_array("von_mises"), nullptr);
  EXPECT_EQ(output::read_exodus_times(dir / "fail" / "results.exo"), std::vector<double>{0.0});

  // A run that converges: t = 0, then one frame per step.
  const fs::path good =
      write(dir / "good.yaml", cube_input(1, gentle_load + "steps: {end_time: 1, n_steps: 2}\n"
                                                           "output: {exodus: true}\n"));
  ASSERT_EQ(run_cli("run -q " + good.string() + " -o " + (dir / "good").string(), dir).exit_code,
            0);
  const auto series = output::read_pvd(dir / "good" / "results.pvd");
  ASSERT_EQ(series.size(), 3u);
  EXPECT_EQ(series[0].time, 0.0);
  EXPECT_EQ(series[0].file, "results_000000.vtu");
  EXPECT_EQ(series[2].time, 1.0);
  EXPECT_EQ(output::read_exodus_times(dir / "good" / "results.exo"),
            (std::vector<double>{0.0, 0.5, 1.0}));
}

TEST(CommandLine, RerunningRemovesTheEarlierRunsFilesOnly) {
  const fs::path dir = scratch();
  const fs::path out = dir / "out";
  const fs::path first = write(
      dir / "first.yaml",
      cube_input(1, gentle_load + "steps: {end_time: 1, n_steps: 4}\noutput: {exodus: true}\n"));
  ASSERT_EQ(run_cli("run -q " + first.string() + " -o " + out.string(), dir).exit_code, 0);
  ASSERT_TRUE(fs::exists(out / "results_000004.vtu"));
  ASSERT_TRUE(fs::exists(out / "results.exo"));
  // The user's own files, and names that only resemble Mortise's, must survive.
  const std::vector<std::string> foreign = {"notes.txt",          "results_0001.vtu",
                                            "results_final.vtu",  "other.pvd",
                                            "results.exo.backup", "my_results_000001.vtu"};
  for (const std::string& name : foreign) write(out / name, "keep me");
  fs::create_directories(out / "results_000009.vtu");  // a directory, not a file of ours
  write(out / "results_000002.vtu.tmp", "left by an interrupted write");

  const fs::path second =
      write(dir / "second.yaml", cube_input(1, gentle_load + "steps: {end_time: 1, n_steps: 1}\n"));
  const Outcome o = run_cli("run " + second.string() + " -o " + out.string(), dir);
  ASSERT_EQ(o.exit_code, 0) << o.out << o.err;
  // 5 frames + .pvd + .exo + summary.json + mortise.log + globals.csv + restart.bin + the .tmp
  EXPECT_THAT(o.out, HasSubstr("removed 12 result file(s) of an earlier run"));
  std::vector<std::string> left;
  for (const auto& entry : fs::directory_iterator(out)) left.push_back(entry.path().filename());
  std::vector<std::string> expected = foreign;
  for (const char* ours :
       {"results.pvd", "results_000000.vtu", "results_000001.vtu", "summary.json", "mortise.log",
        "globals.csv", "restart.bin", "results_000009.vtu"})
    expected.push_back(ours);
  EXPECT_THAT(left, ::testing::UnorderedElementsAreArray(expected));
  for (const std::string& name : foreign) EXPECT_EQ(read(out / name), "keep me");
  EXPECT_EQ(output::read_pvd(out / "results.pvd").size(), 2u);
}

/// Starts `mortise run input -o out` as a child process; returns its pid.
pid_t spawn_run(const fs::path& input, const fs::path& out, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) ::_exit(127);
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
    ::execl(MORTISE_BINARY, MORTISE_BINARY, "run", input.c_str(), "-o", out.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

/// Waits up to `seconds` for the child; the raw wait status, or -1 (then the child is killed).
int wait_for(pid_t pid, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (std::chrono::steady_clock::now() < end) {
    if (::waitpid(pid, &status, WNOHANG) == pid) return status;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return -1;
}

/// Number of steps in summary.json (0 while it does not exist yet).
std::size_t completed_steps(const fs::path& out) {
  std::ifstream in(out / "summary.json");  // written to a temporary and renamed: never partial
  if (!in) return 0;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  return j.is_discarded() ? 0 : j["steps"].size();
}

void interrupt_a_long_run(int signal_number, int expected_exit_code, int n_signals = 1) {
  const fs::path dir = scratch();
  const fs::path out = dir / "out";
  // Thousands of steps: minutes if it were not interrupted.
  const fs::path input = write(
      dir / "long.yaml", cube_input(5, gentle_load + "steps: {end_time: 1, n_steps: 5000}\n"));
  const pid_t pid = spawn_run(input, out, dir / "terminal.txt");
  ASSERT_GT(pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  while (completed_steps(out) < 2 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_GE(completed_steps(out), 2u) << read(dir / "terminal.txt");
  for (int k = 0; k < n_signals; ++k) ASSERT_EQ(::kill(pid, signal_number), 0);
  const int status = wait_for(pid, 120);
  ASSERT_NE(status, -1) << "the run did not stop";
  ASSERT_TRUE(WIFEXITED(status)) << "ended by a signal instead of exiting";
  EXPECT_EQ(WEXITSTATUS(status), expected_exit_code);

  const std::string terminal = read(dir / "terminal.txt");
  EXPECT_THAT(terminal, HasSubstr("interrupted during the step to t = "));
  EXPECT_THAT(terminal, HasSubstr("completed step(s) are kept in"));
  EXPECT_THAT(terminal, HasSubstr("timings: "));
  const nlohmann::json summary = summary_of(out);
  EXPECT_EQ(summary["status"], "interrupted");
  EXPECT_THAT(summary["failure"].get<std::string>(), HasSubstr("interrupted"));
  const std::size_t steps = summary["steps"].size();
  EXPECT_GE(steps, 2u);
  EXPECT_LT(steps, 5000u);
  // Every completed step's frame, after the t = 0 one, and each file is there.
  const auto entries = output::read_pvd(out / "results.pvd");
  ASSERT_EQ(entries.size(), steps + 1);
  for (const auto& e : entries) EXPECT_TRUE(fs::exists(out / e.file)) << e.file;
  EXPECT_DOUBLE_EQ(entries.back().time, summary["steps"].back()["time"].get<double>());
  EXPECT_THAT(read(out / "mortise.log"), HasSubstr("interrupted during the step"));
}

TEST(CommandLine, CtrlCStopsCleanlyAndKeepsTheCompletedSteps) {
  interrupt_a_long_run(SIGINT, 130);
}

TEST(CommandLine, SigtermStopsCleanlyToo) {
  interrupt_a_long_run(SIGTERM, 143);
}

// `timeout -s TERM` signals the process and its group: two SIGTERMs at once are one request.
TEST(CommandLine, TwoSigtermsTogetherStopCleanlyOnce) {
  interrupt_a_long_run(SIGTERM, 143, 2);
}

TEST(CommandLine, GmshMeshesKeepTheThreadCount) {
  // Gmsh's initialisation used to set the OpenMP thread count to 1 after solver.threads was
  // applied, so every Gmsh mesh was solved on one thread.
  const fs::path dir = scratch();
  const std::string text = "mesh:\n  - name: block\n    file: " +
                           (source_dir / "examples/gmsh_uniaxial/block.geo").string() +
                           "\n    size: 0.5\n"
                           "materials:\n  m: {model: neo_hooke, E: 100, nu: 0.3}\n"
                           "bodies:\n  b: {blocks: [block.solid], material: m}\n"
                           "boundary_conditions:\n  - {set: block.xmin, components: [x, y, z], "
                           "value: 0}\n"
                           "solver: {threads: 2}\n";
  const fs::path input = write(dir / "gmsh.yaml", text);
  const Outcome o = run_cli("run " + input.string() + " -o " + (dir / "out").string(), dir);
  ASSERT_EQ(o.exit_code, 0) << o.out << o.err;
  EXPECT_THAT(o.out, HasSubstr("2 thread(s)"));
  EXPECT_EQ(summary_of(dir / "out")["threads"], 2);
}

TEST(CommandLine, GeoWithoutPhysicalGroupsIsReported) {
  const fs::path dir = scratch();
  write(dir / "bare.geo",
        "SetFactory(\"OpenCASCADE\");\nBox(1) = {0, 0, 0, 1, 1, 1};\nMesh.MeshSizeMax = 0.5;\n");
  const fs::path input = write(dir / "bare.yaml",
                               "mesh:\n  - name: part\n    file: bare.geo\n"
                               "materials:\n  m: {model: neo_hooke, E: 100, nu: 0.3}\n"
                               "bodies:\n  b: {blocks: [part.volume_1], material: m}\n");
  // Without sets nothing can support the body, so check also refuses it (exit 3) after the
  // warning about the missing physical groups.
  const Outcome o = run_cli("check " + input.string(), dir);
  EXPECT_EQ(o.exit_code, 3) << o.out << o.err;
  EXPECT_THAT(o.err, HasSubstr("warning: "));
  EXPECT_THAT(o.err, HasSubstr((dir / "bare.geo").string()));
  EXPECT_THAT(o.err, HasSubstr("no physical groups"));
}

}  // namespace
}  // namespace mortise

namespace mortise {
namespace {

// `check` sets the interfaces up as a run would: a tying interface whose sides do not face each
// other is reported by check (exit 3), naming the interface, the node and its coordinates.
TEST(CommandLine, CheckSetsUpTheInterfaces) {
  const fs::path dir = scratch();
  const std::string head =
      "mesh:\n"
      "  - {name: a, box: {min: [0, 0, 0], max: [1, 1, 1], divisions: [2, 2, 2]}}\n"
      "  - {name: b, box: {min: [0, 0, 1], max: [1, 1, 2], divisions: [3, 3, 3]}}\n"
      "materials:\n  m: {model: neo_hooke, E: 100, nu: 0.3}\n"
      "bodies:\n  a: {blocks: [a.box], material: m}\n  b: {blocks: [b.box], material: m}\n"
      "boundary_conditions:\n  - {set: a.zmin, components: [x, y, z], value: 0}\n";
  const fs::path good =
      write(dir / "good.yaml",
            head + "interfaces:\n  - {name: glue, type: tying, slave: b.zmin, master: a.zmax}\n");
  const Outcome ok = run_cli("check " + good.string(), dir);
  EXPECT_EQ(ok.exit_code, 0) << ok.out << ok.err;
  EXPECT_THAT(ok.out, HasSubstr("1 interfaces"));
  // b's top face is 1 away from a's top face: nothing covers it.
  const fs::path bad =
      write(dir / "bad.yaml",
            head + "interfaces:\n  - {name: glue, type: tying, slave: b.zmax, master: a.zmax}\n");
  const Outcome o = run_cli("check " + bad.string(), dir);
  EXPECT_EQ(o.exit_code, 3) << o.out << o.err;
  EXPECT_THAT(o.err, HasSubstr("glue"));
  EXPECT_THAT(o.err, HasSubstr("not covered"));
  EXPECT_THAT(o.err, HasSubstr("("));  // coordinates
}

}  // namespace
}  // namespace mortise
