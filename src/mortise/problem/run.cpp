#include "mortise/problem/run.h"

#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <utility>

#include "mortise/base/log.h"
#include "mortise/base/timer.h"
#include "mortise/problem/global_values.h"
#include "mortise/problem/interface_output.h"
#include "mortise/problem/interface_system.h"
#include "mortise/problem/restart.h"
#include "mortise/problem/rigid_modes.h"
#include "mortise/problem/step_results.h"
#include "mortise/solver/blas_info.h"
#include "mortise/solver/newton.h"
#include "mortise/solver/processes.h"

namespace mortise::problem {
namespace {

/// The peak resident set size of this process so far, in MB (getrusage).
double peak_memory_mb() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0.0;
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // kilobytes on Linux
}

/// "0.0123 s" with three significant digits.
std::string seconds(double s) {
  return fmt::format("{:.3g} s", s);
}

std::string linear_line(const solver::IterationRecord& r) {
  const solver::LinearSolverTimes& t = r.linear_times;
  return fmt::format(
      "      linear solver: {} on {} unknowns, {} nonzeros: factorisation {}{}, solve {}",
      r.linear_backend, r.unknowns, r.matrix_nonzeros, seconds(t.symbolic + t.numeric),
      t.n_symbolic > 0 ? fmt::format(" (symbolic analysis {}: new pattern)", seconds(t.symbolic))
                       : std::string(),
      seconds(t.solve));
}

/// "step 3/4  t = 0.75" for the step that reaches the 3rd of 4 step times; with cutbacks, the
/// completed steps are counted apart from the targets: "step 5, target 3/4  t = 0.75", and a step
/// cut short of its target "step 4, toward target 3/4  t = 0.625".
std::string step_label(const solver::StepRecord& record, std::size_t n_targets) {
  const bool reached = record.increment == 0.0;
  const std::size_t target = reached ? record.next_target : record.next_target + 1;
  const std::string counted =
      reached && static_cast<std::size_t>(record.step) == target
          ? fmt::format("step {}/{}", target, n_targets)
          : fmt::format("step {}, {} {}/{}", record.step, reached ? "target" : "toward target",
                        target, n_targets);
  return fmt::format("{}  t = {:<10.6g}", counted, record.time);
}

/// The forces of a converged step must balance: a larger error than this (relative to the
/// largest forces, step_results.h) is reported. Newton's residual test bounds it far below.
constexpr double equilibrium_warning = 1e-6;

/// The residual Newton had to reach in the step's last iteration (the imbalance of forces is
/// bounded by it over the free dofs: sqrt(n) times it for the sum), or the residual it stopped at
/// when it converged at the round-off floor.
double residual_target(const solver::StepRecord& record) {
  if (record.newton.iterations.empty()) return 0.0;
  const solver::IterationRecord& last = record.newton.iterations.back();
  return std::max(last.residual_target, last.residual_norm);
}

/// The log lines of a converged step's results; `unbalanced`: the forces do not balance beyond
/// what Newton's tolerance explains.
void log_step_results(const InterfaceSystem& system, const StepResults& r, bool unbalanced) {
  for (std::size_t i = 0; i < r.ties.size(); ++i)
    log::detail("  interface {}: max jump {:.3e}", system.tying_interfaces()[i].name,
                r.ties[i].max_jump);
  for (std::size_t c = 0; c < r.contacts.size(); ++c) {
    const contact::ContactState& cs = r.contacts[c];
    log::detail(
        "  contact {}: {} active of {}, slave force ({:.6g}, {:.6g}, {:.6g}), max "
        "penetration {:.3e}",
        system.contact_interfaces()[c]->name(), cs.n_active, cs.slave_nodes.size(),
        cs.total_slave_force.x(), cs.total_slave_force.y(), cs.total_slave_force.z(),
        cs.max_penetration);
  }
  for (std::size_t c = 0; c < r.contacts.size(); ++c) {
    const contact::ContactInterface& ci = *system.contact_interfaces()[c];
    const contact::ContactState& cs = r.contacts[c];
    if (cs.deepest >= 0 && cs.max_penetration > ci.penetration_warning())
      log::warning(
          "contact interface '{}' at t = {:.6g}: slave node {} penetrates the master side by "
          "{:.4g}, more than `penetration_warning` = {:.4g} (0.01 x the slave face size by "
          "default): the formulation leaves a nodal penetration there (normal_gap in "
          "interface_{}.pvd)",
          ci.name(), r.time, cs.slave_nodes[cs.deepest], cs.max_penetration,
          ci.penetration_warning(), file_stem(ci.name()));
    if (cs.deepest_prescribed >= 0 && cs.max_prescribed_penetration > ci.penetration_warning())
      log::warning(
          "contact interface '{}' at t = {:.6g}: slave node {} lies {:.4g} behind the master side; "
          "its displacement is prescribed in every direction, so it takes no contact force: "
          "prescribe fewer of its components, or leave it out of the slave side",
          ci.name(), r.time, cs.slave_nodes[cs.deepest_prescribed], cs.max_prescribed_penetration);
  }
  const Equilibrium& e = r.equilibrium;
  log::detail(
      "  equilibrium: loads ({:.6g}, {:.6g}, {:.6g}) + reactions ({:.6g}, {:.6g}, {:.6g}) "
      "= {:.3e} of {:.6g}",
      e.applied.x(), e.applied.y(), e.applied.z(), e.reactions.x(), e.reactions.y(),
      e.reactions.z(), e.error, e.force_scale);
  if (unbalanced)
    log::warning(
        "at t = {:.6g} the loads and reactions balance only to {:.3e} of the forces ({:.6g}): "
        "loads ({:.6g}, {:.6g}, {:.6g}), reactions ({:.6g}, {:.6g}, {:.6g}); tighten "
        "solver.newton.residual_rel",
        r.time, e.error, e.reference_scale, e.applied.x(), e.applied.y(), e.applied.z(),
        e.reactions.x(), e.reactions.y(), e.reactions.z());
}

/// The step's entry of summary.json: Newton's record, the interfaces and the force balance.
nlohmann::json step_entry(const solver::StepRecord& record, const InterfaceSystem& system,
                          const StepResults& r, const std::vector<nlohmann::json>& active_history) {
  nlohmann::json step = step_json(record);
  for (std::size_t i = 0; i < r.ties.size(); ++i)
    step["interfaces"].push_back(
        {{"name", system.tying_interfaces()[i].name}, {"max_jump", r.ties[i].max_jump}});
  for (std::size_t c = 0; c < r.contacts.size(); ++c) {
    nlohmann::json j = contact_json(*system.contact_interfaces()[c], r.contacts[c]);
    j["active_set_per_iteration"] = active_history[c];
    step["interfaces"].push_back(std::move(j));
  }
  step["equilibrium"] = equilibrium_json(r.equilibrium);
  return step;
}

/// The checks' view of each interface, in input order.
std::vector<InterfaceCheckData> check_data(const input::ProblemConfig& config,
                                           const StepResults& r) {
  std::vector<InterfaceCheckData> data(config.interfaces.size());
  std::size_t n_ties = 0, n_contacts = 0;
  for (std::size_t i = 0; i < config.interfaces.size(); ++i) {
    if (config.interfaces[i].kind == input::InterfaceKind::contact) {
      if (n_contacts < r.contacts.size()) data[i].contact = r.contacts[n_contacts];
      ++n_contacts;
    } else {
      if (n_ties < r.ties.size()) data[i].jumps = r.ties[n_ties].jumps;
      ++n_ties;
    }
  }
  return data;
}

/// How the run is shared among processes (summary.json "parallel").
nlohmann::json parallel_json(const input::ProblemConfig& config, const InterfaceSystem& system,
                             const std::optional<mesh::MeshPartition>& partition,
                             bool distributed_assembly) {
  const int n_processes = solver::process_count();
  nlohmann::json parallel = {
      {"processes", n_processes},
      {"assembly", distributed_assembly ? "distributed" : "replicated"},
      {"linear_solve", n_processes > 1 && solver::uses_petsc(config.solver.linear.kind)
                           ? "distributed"
                           : "replicated"}};
  if (partition) parallel["cells_per_process"] = partition->cell_counts();
  // The interfaces' search and mortar integration are shared (each process its range of the
  // slave faces, the outputs exchanged: InterfaceSystem's constructor): the ties' set-up, and the
  // contact evaluation's face loop with its linearisation. What follows the exchange (the ties'
  // condensation, the contact active set and condensation) runs whole on every process, alike.
  if (n_processes > 1 && !system.interface_names().empty()) {
    nlohmann::json interfaces = nlohmann::json::object();
    if (!system.tying_interfaces().empty()) interfaces["tying_integration"] = "distributed";
    if (!system.contact_interfaces().empty()) {
      interfaces["contact_integration"] = "distributed";
      interfaces["contact_active_set"] = "replicated";
      log::detail(
          "contact interfaces: each process searches and integrates 1/{} of the slave faces; the "
          "results are exchanged and the active set decided by every process alike",
          n_processes);
    }
    parallel["interfaces"] = interfaces;
  }
  return parallel;
}

RunResult run_logged(const input::ProblemConfig& config, const RunOptions& options, Timer& timer,
                     RunResult result, std::size_t removed,
                     const std::optional<RestartPoint>& restart) {
  RunTimings& timings = result.timings;
  const mesh::Mesh mesh = build_mesh(config);
  SolidModel model(mesh, describe_model(config, mesh));
  // The interfaces first (their set-up errors name the node and where it is), then, before
  // anything is assembled or solved: a body free to move makes the system singular.
  InterfaceSystem tied(config, mesh, model);
  require_held_in_place(config, mesh, model.description());
  const std::string text = input_text(config);
  const std::filesystem::path restart_path = result.output_directory / restart_file_name;
  if (restart) check_restart(*restart, restart_path, text, config, mesh, tied);
  const MeshFingerprint mesh_fingerprint = fingerprint(mesh);
  // On several processes: the mesh partition, the cells of this process's piece of the results,
  // and, with a PETSc solver, the distributed assembly (each process computes the cells of its
  // nodes, of the slave nodes tied to them and of the contact slave nodes; the PETSc matrix gets
  // its rows from their owners).
  std::optional<mesh::MeshPartition> partition;
  std::optional<mesh::SubMesh> piece;
  std::optional<solver::RowOwnership> row_ownership;
  bool distributed_assembly = false;
  const int rank = solver::process_rank(), n_processes = solver::process_count();
  if (n_processes > 1) {
    Timer partition_timer;
    partition = partition_mesh(mesh, n_processes);
    piece = mesh::extract_cells(mesh, partition->cells_of(rank));
    const std::vector<Index> sizes = partition->cell_counts();
    log::info("mesh partition (Scotch): {} parts of {} to {} cells, in {}", n_processes,
              *std::min_element(sizes.begin(), sizes.end()),
              *std::max_element(sizes.begin(), sizes.end()), seconds(partition_timer.seconds()));
    if (solver::uses_petsc(config.solver.linear.kind)) {
      row_ownership = tied.distribute(partition->node_owner, rank);
      distributed_assembly = true;
    }
  }
  log::info("mortise: {} | {} nodes, {} cells, {} dofs, {} blocks, {} thread(s){}",
            config.title.empty() ? config.source.filename().string() : config.title, mesh.n_nodes(),
            mesh.n_cells(), model.n_dofs(), mesh.blocks.size(), omp_get_max_threads(),
            n_processes > 1
                ? fmt::format(
                      ", {} MPI processes ({} assembly, {} linear solve, results in {} pieces)",
                      n_processes, distributed_assembly ? "distributed" : "replicated",
                      solver::uses_petsc(config.solver.linear.kind) ? "distributed" : "replicated",
                      n_processes)
                : std::string());
  if (n_processes > 1 && !solver::uses_petsc(config.solver.linear.kind))
    log::warning(
        "linear solver {} is serial: each of the {} processes solves the whole system; choose "
        "solver.linear: mumps, gamg or hypre to distribute it",
        solver::name(config.solver.linear.kind), n_processes);
  const solver::BlasInfo blas = solver::blas_info();
  log::info("linear algebra: {} ({})", blas.name, blas.path);
  if (!blas.optimised)
    log::warning(
        "{} makes CHOLMOD several times slower: run scripts/setup.sh (or install "
        "libopenblas0-pthread)",
        blas.name);
  if (removed > 0)
    log::info("removed {} result file(s) of an earlier run from {}", removed,
              result.output_directory.string());

  RunSummary summary(
      options.write_files ? result.output_directory / summary_file_name : std::filesystem::path(),
      {{"mortise_version", MORTISE_VERSION},
       {"input", config.source.string()},
       {"title", config.title},
       {"mesh", {{"nodes", mesh.n_nodes()}, {"cells", mesh.n_cells()}, {"dofs", model.n_dofs()}}},
       {"threads", omp_get_max_threads()},
       {"processes", solver::process_count()},
       {"parallel", parallel_json(config, tied, partition, distributed_assembly)},
       {"blas", {{"name", blas.name}, {"path", blas.path}, {"optimised", blas.optimised}}}});
  if (restart) {
    summary.resume(*restart);
    result.restarted_from_step = restart->step;
    log::info("restart: continuing from step {} (t = {:.6g}) stored in {}", restart->step,
              restart->time, restart_path.string());
  }
  const std::optional<double> resume_up_to =
      restart ? std::optional<double>(restart->time) : std::nullopt;
  std::optional<ResultWriter> writer;
  std::optional<InterfaceOutput> interface_output;
  std::optional<GlobalValuesCsv> globals;
  // A result file could not be written (a full disk): summary.json says so if it still can be
  // written (it is small; otherwise its previous complete version stays), and the caller reports
  // the error (exit code 4).
  const auto record_output_failure = [&](const OutputError& e) {
    summary["status"] = "output_failed";
    summary["failure"] = e.what();
    summary["wall_seconds"] = timer.seconds();
    summary.write_if_possible();
  };
  timings.setup = timer.seconds();
  if (options.write_files) {
    Timer output_timer;
    try {
      writing([&] {
        writer.emplace(config, mesh, model, result.output_directory,
                       !tied.tying_interfaces().empty(), resume_up_to, piece ? &*piece : nullptr);
        if (solver::process_rank() == 0) {  // the files of the whole model: process 0's
          interface_output.emplace(result.output_directory, tied, mesh, resume_up_to);
          globals.emplace(result.output_directory / globals_file_name, config, mesh, tied,
                          restart ? restart->step : -1);
        }
        summary.write();
      });
      // After every process set up its writer (a restart's later steps are removed by then).
      // The reference configuration: frame 0 of every series and row 0 of globals.csv.
      if (!restart) {
        const StepResults initial = reference_results(model, tied);
        writing([&] {
          writer->write_initial();
          if (interface_output)
            interface_output->write(0.0,
                                    std::span<const double>(initial.u.data(), initial.u.size()),
                                    initial.ties, initial.contacts);
          if (globals) globals->write_initial(initial);
        });
      }
    } catch (const OutputError& e) {
      record_output_failure(e);
      throw;
    }
    timings.output += output_timer.seconds();
  }

  const solver::NewtonSettings& newton = config.solver.newton;
  solver::SteppingSettings steps{config.steps.times, config.steps.max_cutbacks,
                                 config.steps.extrapolate};
  solver::LinearSolver linear(config.solver.linear);
  if (linear.wants_near_null_space()) linear.set_near_null_space(tied.near_null_space());
  // Each process's rows are complete only on that process: the nodes' owners own the rows.
  if (row_ownership) linear.set_row_ownership(*row_ownership);

  fem::Vector state = tied.initial_state();
  solver::SteppingStart start;
  int max_cutbacks_used = 0;
  if (restart) {
    state = Eigen::Map<const fem::Vector>(restart->state.data(),
                                          static_cast<Eigen::Index>(restart->state.size()));
    for (std::size_t c = 0; c < restart->contacts.size(); ++c)
      tied.contact_interfaces()[c]->restore(restart->contacts[c].snapshot);
    tied.restore_contact_pattern(restart->pattern);
    start = {restart->step, restart->time, restart->next_target, restart->increment,
             restart->target_cutbacks};
    max_cutbacks_used = restart->max_cutbacks_used;
  }
  bool stop_requested = false;      // RunOptions::stop_after_step
  std::optional<StepResults> last;  // of the last converged step
  double force_scale = 0;           // the largest of the steps so far (Equilibrium)
  for (const nlohmann::json& step : summary.json()["steps"])  // a restart's earlier steps
    if (step.contains("equilibrium"))
      force_scale = std::max(force_scale, step["equilibrium"].value("reference_scale", 0.0));
  const int every = std::max(1, config.output.every);
  // Per contact interface, the active-set history of the current step's iterations.
  std::vector<nlohmann::json> active_history(tied.contact_interfaces().size(),
                                             nlohmann::json::array());
  int history_step = -1;
  // Work since the last completed step (for its verbose timing line), from the iterations.
  Timer step_timer;
  double step_assembly = 0, step_linear = 0, extra_assembly = 0;
  InterfaceSystem::AssemblyPhases phases_before = tied.phases();  // at the last completed step
  const auto on_iteration = [&](int step, double t, const solver::IterationRecord& r) {
    log::info(
        "  step {:3d}  t = {:<10.6g} iter {:2d}  |R| = {:.3e}  |du| = {:.3e}{}{}{}", step, t,
        r.iteration, r.residual_norm, r.increment_norm,
        r.fgmres_iterations > 0 ? fmt::format("  fgmres {}", r.fgmres_iterations) : std::string(),
        r.linear_times.krylov_iterations > 0
            ? fmt::format("  krylov {}", r.linear_times.krylov_iterations)
            : std::string(),
        r.note.empty() ? std::string() : "  " + r.note);
    if (step != history_step || r.iteration == 0) {
      for (auto& h : active_history) h = nlohmann::json::array();
      history_step = step;
    }
    for (std::size_t c = 0; c < tied.contact_interfaces().size(); ++c) {
      const auto change = tied.contact_interfaces()[c]->last_change();
      active_history[c].push_back(
          {{"active", change.n_active}, {"added", change.added}, {"removed", change.removed}});
    }
    step_assembly += r.assembly_seconds;
    step_linear += r.linear_times.symbolic + r.linear_times.numeric + r.linear_times.solve;
    log::detail("      assembly {}", seconds(r.assembly_seconds));
    if (!r.linear_backend.empty()) log::detail("{}", linear_line(r));
  };
  const auto on_cutback = [&](const solver::CutbackRecord& c) {
    log::info(
        "cutback: step {} from t = {:.6g} to t = {:.6g} failed: {}; increment {:.4g} -> {:.4g} "
        "(cutback {} of at most {})",
        c.step, c.from_time, c.failed_time, c.reason, c.old_increment, c.new_increment, c.cutback,
        c.max_cutbacks);
    summary.add_cutback(c);
  };
  const auto on_step = [&](const solver::StepRecord& record, const fem::Vector& solver_state) {
    Timer assembly_timer;
    // Once per step: the reactions, the interfaces' forces and multipliers.
    last = evaluate_step(model, tied, record.time, solver_state, force_scale);
    const StepResults& r = *last;
    force_scale = r.equilibrium.reference_scale;
    const double reaction_assembly = assembly_timer.seconds();
    extra_assembly += reaction_assembly;
    step_assembly += reaction_assembly;
    const double explained =
        10.0 * std::sqrt(static_cast<double>(tied.n_dofs())) * residual_target(record);
    log_step_results(
        tied, r, r.equilibrium.error > equilibrium_warning && r.equilibrium.imbalance > explained);
    log::info("{}  converged in {} iteration(s){}{}", step_label(record, config.steps.times.size()),
              record.newton.iterations.size() - 1,
              record.cutbacks ? fmt::format(" after {} cutback(s)", record.cutbacks) : "",
              record.newton.convergence == solver::Convergence::round_off_floor
                  ? " (at the round-off floor)"
                  : "");
    double step_output = 0;
    if (options.write_files) {
      Timer output_timer;
      const bool final_step =
          std::abs(record.time - config.steps.end_time()) <= 1e-12 * config.steps.end_time();
      writing([&] {
        if (record.step % every == 0 || final_step) {
          const std::vector<double> z = tied.multiplier_field(r.ties);
          writer->write(record.time, r.u, r.reactions,
                        r.ties.empty() ? std::span<const double>() : std::span<const double>(z));
          if (interface_output)
            interface_output->write(record.time, std::span<const double>(r.u.data(), r.u.size()),
                                    r.ties, r.contacts);
        }
        if (globals) globals->write(record, r);
      });
      nlohmann::json step = step_entry(record, tied, r, active_history);
      step["wall_seconds"] = step_timer.seconds();
      // This step's phases: assembly over all its attempts (cutbacks included), the linear
      // solver of the converged Newton solve, and the output so far.
      const InterfaceSystem::AssemblyPhases& p = tied.phases();
      const solver::LinearSolverTimes& lt = record.newton.linear_times;
      step["timings"] = {{"solid", p.solid - phases_before.solid + reaction_assembly},
                         {"interfaces", p.interfaces - phases_before.interfaces},
                         {"condensation", p.condensation - phases_before.condensation},
                         {"symbolic", lt.symbolic},
                         {"numeric", lt.numeric},
                         {"solve", lt.solve},
                         {"output", output_timer.seconds()}};
      summary.add_step(std::move(step));
      summary.write();
      // Last, so that the restart point never lies ahead of the files written.
      max_cutbacks_used = std::max(max_cutbacks_used, record.cutbacks);
      RestartPoint point;
      point.step = record.step;
      point.time = record.time;
      point.next_target = record.next_target;
      point.increment = record.increment;
      point.target_cutbacks = record.target_cutbacks;
      point.max_cutbacks_used = max_cutbacks_used;
      point.input_text = text;
      point.times = config.steps.times;
      point.max_cutbacks = config.steps.max_cutbacks;
      point.mesh = mesh_fingerprint;
      point.processes = solver::process_count();
      point.state.assign(solver_state.data(), solver_state.data() + solver_state.size());
      for (const auto& ci : tied.contact_interfaces())
        point.contacts.push_back({ci->name(), ci->snapshot()});
      writing([&] {
        if (solver::process_rank() == 0) write_restart(restart_path, point, tied.contact_pattern());
      });
      step_output = output_timer.seconds();
      timings.output += step_output;
    }
    log::detail(
        "  step {:3d} took {} (assembly {}: elements {}, contact evaluation {}, condensation {}; "
        "linear solver {}; output {})",
        record.step, seconds(step_timer.seconds()), seconds(step_assembly),
        seconds(tied.phases().solid - phases_before.solid + reaction_assembly),
        seconds(tied.phases().interfaces - phases_before.interfaces),
        seconds(tied.phases().condensation - phases_before.condensation), seconds(step_linear),
        seconds(step_output));
    step_timer.reset();
    step_assembly = step_linear = 0;
    phases_before = tied.phases();
    if (options.stop_after_step > 0 && record.step == options.stop_after_step)
      stop_requested = true;
  };
  solver::SteppingObserver observer;
  observer.on_iteration = on_iteration;
  observer.on_step = on_step;
  observer.on_cutback = on_cutback;
  observer.stop = [&] { return stop_requested || (options.stop && options.stop()); };
  solver::SteppingResult stepping;
  try {
    stepping = solver::run_steps(tied, state, steps, newton, linear, observer, start);
  } catch (const OutputError& e) {
    record_output_failure(e);
    throw;
  }
  result.n_steps = static_cast<int>(stepping.steps.size());
  result.completed = stepping.completed;
  result.interrupted = stepping.interrupted;
  timings.assembly = stepping.assembly_seconds + extra_assembly;
  timings.solid_assembly = tied.phases().solid + extra_assembly;
  timings.interface_evaluation = tied.phases().interfaces;
  timings.condensation = tied.phases().condensation;
  timings.symbolic = stepping.linear_times.symbolic;
  timings.numeric = stepping.linear_times.numeric;
  timings.factorisation = stepping.linear_times.symbolic + stepping.linear_times.numeric;
  timings.linear_solve = stepping.linear_times.solve;

  if (stepping.interrupted) {
    result.failure = stepping.failure;
    result.exit_code = exit_interrupted;
  } else if (!stepping.completed) {
    result.failure = stepping.failure;
    result.exit_code = exit_not_converged;
    log::error("run stopped: {}", stepping.failure);
  } else {
    const double t_end = config.steps.end_time();
    // A run restarted after its last step has no step of its own: the checks see the state
    // that was restored, evaluated here.
    if (!last) last = evaluate_step(model, tied, t_end, state, force_scale);
    const StepResults& r = *last;
    const std::vector<InterfaceCheckData> interface_data = check_data(config, r);
    CheckContext context{config,      mesh,  model,          r.u,
                         r.reactions, t_end, interface_data, r.equilibrium};
    for (std::size_t i = 0; i < r.ties.size(); ++i) {
      const tying::TyingInterface& ti = tied.tying_interfaces()[i];
      summary.add_interface(tie_json(ti, r.ties[i]));
      result.interfaces.push_back(
          {ti.name, ti.kept.size(), ti.removed.size(), r.ties[i].max_jump, r.ties[i].slave_force});
    }
    for (std::size_t c = 0; c < r.contacts.size(); ++c)
      summary.add_interface(contact_json(*tied.contact_interfaces()[c], r.contacts[c]));
    bool all_passed = true;
    for (const input::Check& check : config.checks) {
      CheckResult c = evaluate_check(check, context);
      log::info("check {:<24} {}  measured {:.17g}  expected {:.17g}  tol {:.3g}  {}", c.name,
                c.passed ? "PASS" : "FAIL", c.measured, c.expect, c.tolerance, c.description);
      all_passed = all_passed && c.passed;
      summary.add_check(c);
      result.checks.push_back(std::move(c));
    }
    result.exit_code = all_passed ? exit_ok : exit_checks_failed;
  }
  summary["status"] = result.exit_code == exit_ok              ? "ok"
                      : result.exit_code == exit_checks_failed ? "checks_failed"
                      : result.exit_code == exit_interrupted   ? "interrupted"
                                                               : "not_converged";
  if (!result.failure.empty()) summary["failure"] = result.failure;
  // The figures up to here (writing this last summary is not counted).
  result.wall_seconds = timings.total = timer.seconds();
  timings.peak_memory_mb = peak_memory_mb();
  if (solver::process_count() > 1) {  // every process's peak, for summary.json "parallel"
    std::vector<double> peaks(static_cast<std::size_t>(solver::process_count()), 0.0);
    peaks[static_cast<std::size_t>(solver::process_rank())] = timings.peak_memory_mb;
    solver::sum_over_processes(peaks);
    summary["parallel"]["peak_memory_mb"] = peaks;
  }
  if (options.write_files) {
    summary["timings"] = timings_json(timings);
    summary["wall_seconds"] = result.wall_seconds;
    summary.write();
  }
  log::info(
      "timings: set-up {}, assembly {} (elements {}, contact evaluation {}, condensation {}), "
      "linear solver {} (symbolic {}, numeric {}, solve {}), output {}, other {}, total {}; peak "
      "memory {:.0f} MB",
      seconds(timings.setup), seconds(timings.assembly), seconds(timings.solid_assembly),
      seconds(timings.interface_evaluation), seconds(timings.condensation),
      seconds(timings.linear()), seconds(timings.symbolic), seconds(timings.numeric),
      seconds(timings.linear_solve), seconds(timings.output), seconds(timings.other()),
      seconds(timings.total), timings.peak_memory_mb);
  if (result.interrupted)
    log::notice(
        "{}; the {} completed step(s) are kept{}", result.failure, result.n_steps,
        options.write_files
            ? fmt::format(" in {}", std::filesystem::absolute(result.output_directory).string())
            : std::string());
  if (options.write_files)
    log::info("results: {}", std::filesystem::absolute(result.output_directory).string());
  return result;
}

}  // namespace

RunResult run(const input::ProblemConfig& config, const RunOptions& options) {
  Timer timer;
  RunResult result;
  if (config.solver.threads > 0) omp_set_num_threads(config.solver.threads);
  result.output_directory = options.output_directory.value_or(config.output.directory);
  std::size_t removed = 0;
  std::optional<log::FileLog> log_file;
  std::optional<RestartPoint> restart;
  if (options.restart && !options.write_files)
    fail("internal error: a restart needs the output directory (write_files)");
  validate_output_fields(config.output);  // an input error (exit 3), before the folder changes
  if (options.write_files) {
    // Before anything is read or solved: a folder that cannot be written is reported now. On
    // several processes, process 0 prepares it and writes the log; the others wait for it.
    const bool first = solver::process_rank() == 0;
    writing([&] {
      if (first) prepare_output_directory(result.output_directory);
    });
    // A restart file that is missing or damaged is reported before anything in the folder changes.
    if (options.restart) restart = read_restart(result.output_directory / restart_file_name);
    writing([&] {
      if (!first) return;
      if (!options.restart) removed = remove_previous_results(result.output_directory);
      log_file.emplace(result.output_directory / log_file_name, options.restart);
    });
  }
  try {
    return run_logged(config, options, timer, std::move(result), removed, restart);
  } catch (const std::exception& e) {
    // The caller reports it on the terminal; the log file gets the same line.
    log::file_only(fmt::format("error: {}", e.what()));
    throw;
  }
}

}  // namespace mortise::problem
