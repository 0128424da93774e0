// mortise: the command-line program, a thin layer over libmortise.
//
//   mortise run FILE [-o DIR] [-q | -v | --debug]   solve; DIR gets results.pvd (+ .vtu),
//               [--restart]                         results.exo, summary.json, mortise.log,
//                                                   restart.bin; --restart continues from it
//   mortise check FILE                              validate the input (and its mesh) only:
//                                                   names, mesh, every body held in place,
//                                                   the interfaces set up (their checks)
//
// Exit codes (problem::ExitCode; README.md and docs/input.md list them too): 0 success; 1 a check
// failed; 2 a step did not converge; 3 bad input or mesh; 4 any other failure; 64 bad command
// line; 130 interrupted by SIGINT (Ctrl-C), 143 by SIGTERM.
#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <cstdlib>

#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>

#include "mortise/base/error.h"
#include "mortise/base/interrupt.h"
#include "mortise/base/log.h"
#include "mortise/input/input_reader.h"
#include "mortise/problem/interface_system.h"
#include "mortise/problem/output_fields.h"
#include "mortise/problem/rigid_modes.h"
#include "mortise/problem/run.h"
#include "mortise/solver/processes.h"

namespace {

constexpr const char* exit_codes_text =
    "Exit codes:\n"
    "  0    success (every check passed)\n"
    "  1    a check failed\n"
    "  2    a step did not converge (cutbacks exhausted)\n"
    "  3    bad input file or mesh (the message names file:line:column and the key)\n"
    "  4    any other failure (output cannot be written, out of memory, internal error)\n"
    "  64   bad command line\n"
    "  130  interrupted by SIGINT (Ctrl-C), 143 by SIGTERM: completed steps are kept,\n"
    "       summary.json says \"interrupted\"";

int report(const std::exception& e, int code) {
  mortise::log::error("{}", e.what());
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace mortise;
  CLI::App app{
      "Mortise: quasi-static finite-deformation solids (linear elastic, St. Venant-Kirchhoff,\n"
      "neo-Hooke) with mortar mesh tying of non-matching meshes and frictionless mortar contact;\n"
      "Newton with load stepping and cutback, CHOLMOD/UMFPACK, VTU/PVD and Exodus output.\n"
      "The input format: docs/input.md.",
      "mortise"};
  app.footer(exit_codes_text);
  app.set_version_flag("--version", fmt::format("mortise {}", MORTISE_VERSION));
  app.require_subcommand(1);

  std::string input;
  std::string output;
  bool quiet = false, verbose = false, debug = false, restart = false;
  int stop_after_step = 0;
  CLI::App* run_cmd =
      app.add_subcommand("run", "solve a problem file and write its results into a directory");
  run_cmd->footer(
      std::string(
          "Writes into the output directory: results.pvd and results_<n>.vtu (frame 0 "
          "is the\nundeformed mesh at t = 0), results.exo (if output.exodus), "
          "summary.json, and\nmortise.log (a copy of what is printed). Files of an "
          "earlier run with these names\nare removed first; other files are kept. "
          "Ctrl-C stops after the current Newton\niteration and keeps the completed "
          "steps (a second Ctrl-C quits at once). After every converged step\n"
          "restart.bin is written; --restart continues from it. Under mpirun -np N each step is\n"
          "results_<n>.pvtu with one piece per process, results_<n>_p<k>.vtu.\n\n") +
      exit_codes_text);
  run_cmd->add_option("file", input, "problem file (YAML)")->required();
  run_cmd->add_option("-o,--output", output,
                      "output directory (default: output.directory of the file, relative to it)");
  run_cmd->add_flag("-q,--quiet", quiet, "print warnings and errors only");
  run_cmd->add_flag("-v,--verbose", verbose,
                    "also print per Newton iteration the assembly time and the linear solver's "
                    "backend, size, factorisation and solve times, and per step its wall time");
  run_cmd->add_flag("--debug", debug,
                    "as --verbose, plus debugging details (contact active sets per iteration)");
  run_cmd->add_flag("--restart", restart,
                    "continue the run stored in the output directory from its last converged "
                    "step (restart.bin); its result files are kept and appended to. Refused "
                    "(exit code 3) when the input changed other than in title, output, checks "
                    "or later steps, or when there is no restart file");
  // Testing only (hidden): stop as if interrupted once this step and its files are written.
  run_cmd->add_option("--stop-after-step", stop_after_step)->group("");

  CLI::App* check_cmd = app.add_subcommand(
      "check",
      "validate a problem file, its mesh, its interfaces and that every body is held in place");
  check_cmd->add_option("file", input, "problem file (YAML)")->required();
  check_cmd->footer(exit_codes_text);

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "error: {}\nRun 'mortise --help' (or 'mortise run --help') for usage.\n",
               e.what());
    return problem::exit_usage;
  }
  // Several MPI processes (mpirun -np N): MPI starts now; all but the first print nothing and
  // write only their piece of the VTU results (solver/processes.h).
  try {
    solver::start_processes();
  } catch (const Error& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return problem::exit_usage;
  }
  if (solver::process_rank() > 0) log::set_terminal(false);
  log::set_level(quiet     ? log::Level::quiet
                 : debug   ? log::Level::debug
                 : verbose ? log::Level::verbose
                           : log::Level::normal);

  input::ProblemConfig config;
  try {
    config = input::read_problem(input);
  } catch (const Error& e) {
    return report(e, problem::exit_input_error);
  } catch (const std::exception& e) {
    return report(e, problem::exit_failure);
  }

  if (check_cmd->parsed()) {
    try {
      const mesh::Mesh mesh = problem::build_mesh(config);
      const problem::SolidModelDescription d = problem::describe_model(config, mesh);
      // The interfaces are set up as a run would (search, integration, coverage, initial
      // penetration): sides that do not face each other are reported here, not at run time.
      problem::SolidModel model(mesh, d);
      const problem::InterfaceSystem system(config, mesh, model);
      problem::require_held_in_place(config, mesh, d);
      problem::validate_output_fields(config.output);
      if (solver::process_rank() == 0)  // under mpirun: once
        fmt::print(
            "{}: ok ({} nodes, {} cells, {} blocks, {} bodies, {} interfaces, {} steps, {} "
            "checks)\n",
            input, mesh.n_nodes(), mesh.n_cells(), mesh.blocks.size(), config.bodies.size(),
            config.interfaces.size(), config.steps.times.size(), config.checks.size());
      return problem::exit_ok;
    } catch (const Error& e) {
      return report(e, problem::exit_input_error);
    } catch (const std::exception& e) {
      return report(e, problem::exit_failure);
    }
  }

  problem::RunOptions options;
  if (!output.empty()) options.output_directory = output;
  options.restart = restart;
  options.stop_after_step = stop_after_step;
  const InterruptHandler interrupt_handler;
  // Polled before every Newton iteration; on several processes they decide together (a signal
  // reaches them at slightly different times, and they must stop at the same iteration).
  options.stop = [] { return solver::any_process(interrupt_requested()); };
  try {
    const problem::RunResult result = problem::run(config, options);
    if (result.exit_code == problem::exit_interrupted && interrupt_signal() == SIGTERM)
      return 128 + SIGTERM;
    return result.exit_code;
  } catch (const OutputError& e) {
    return report(e, problem::exit_failure);
  } catch (const Error& e) {
    return report(e, problem::exit_input_error);
  } catch (const std::exception& e) {
    return report(e, problem::exit_failure);
  }
}
