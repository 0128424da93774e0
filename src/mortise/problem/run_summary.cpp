#include "mortise/problem/run_summary.h"

#include <cmath>
#include <fstream>

#include "mortise/base/error.h"
#include "mortise/base/interrupt.h"
#include "mortise/base/log.h"
#include "mortise/output/atomic_file.h"
#include "mortise/solver/processes.h"

namespace mortise::problem {
namespace {

nlohmann::json vec_json(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

}  // namespace

RunSummary::RunSummary(std::filesystem::path path, nlohmann::json header)
    : path_(std::move(path)), json_(std::move(header)) {
  json_["steps"] = nlohmann::json::array();
  json_["cutbacks"] = nlohmann::json::array();
  json_["checks"] = nlohmann::json::array();
  json_["status"] = "running";
}

void RunSummary::resume(const RestartPoint& point) {
  nlohmann::json old;
  try {
    std::ifstream in(path_);
    if (in) old = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    log::warning("restart: '{}' cannot be read ({}); its earlier steps are not carried over",
                 path_.string(), e.what());
  }
  const auto kept = [&](const char* key) {
    nlohmann::json out = nlohmann::json::array();
    if (old.is_object() && old.contains(key) && old[key].is_array())
      for (const nlohmann::json& s : old[key])
        if (s.is_object() && s.value("step", 0) <= point.step) out.push_back(s);
    return out;
  };
  json_["steps"] = kept("steps");
  json_["cutbacks"] = kept("cutbacks");
  nlohmann::json restarts = nlohmann::json::array();
  if (old.is_object() && old.contains("restarts") && old["restarts"].is_array())
    for (const nlohmann::json& r : old["restarts"])
      if (r.is_object() && r.value("step", 0) <= point.step) restarts.push_back(r);
  restarts.push_back({{"step", point.step}, {"time", point.time}});
  json_["restarts"] = restarts;
  json_["restarted_from_step"] = point.step;
}

void RunSummary::add_cutback(const solver::CutbackRecord& cutback) {
  json_["cutbacks"].push_back(cutback_json(cutback));
}

void RunSummary::add_check(const CheckResult& check) {
  json_["checks"].push_back(check_json(check));
}

RunSummary::~RunSummary() {
  if (!path_.empty() && solver::process_rank() == 0) set_last_words("", "");
}

void RunSummary::write() const {
  if (path_.empty() || solver::process_rank() > 0) return;
  try {
    output::write_file_atomically(path_, json_.dump(2) + '\n', "summary");
  } catch (const OutputError&) {
    throw;
  } catch (const Error& e) {
    throw OutputError(e.what());
  }
  // What the file says if a second signal ends the process before the next write: interrupted,
  // with the steps completed so far.
  if (json_.value("status", "") == "running") {
    nlohmann::json last = json_;
    last["status"] = "interrupted";
    last["failure"] = "quit at once by a second signal; the steps listed had completed";
    set_last_words(path_.string(), last.dump(2) + '\n');
  } else {
    set_last_words("", "");
  }
}

void RunSummary::write_if_possible() const noexcept {
  try {
    write();
  } catch (...) {
  }
}

nlohmann::json step_json(const solver::StepRecord& record) {
  nlohmann::json iterations = nlohmann::json::array();
  for (const auto& it : record.newton.iterations)
    iterations.push_back({{"iteration", it.iteration},
                          {"residual_norm", it.residual_norm},
                          {"increment_norm", it.increment_norm},
                          {"assembly_seconds", it.assembly_seconds},
                          {"linear_seconds", it.linear_times.symbolic + it.linear_times.numeric +
                                                 it.linear_times.solve},
                          {"krylov_iterations", it.linear_times.krylov_iterations},
                          {"fgmres_iterations", it.fgmres_iterations}});
  return {{"step", record.step},
          {"time", record.time},
          {"cutbacks", record.cutbacks},
          {"converged", record.newton.converged},
          {"convergence", std::string(solver::name(record.newton.convergence))},
          {"linear_solver", record.newton.linear_backend},
          {"iterations", iterations}};
}

nlohmann::json equilibrium_json(const Equilibrium& e) {
  return {{"applied_load", vec_json(e.applied)},
          {"reactions", vec_json(e.reactions)},
          {"interface_forces", vec_json(e.interfaces)},
          {"force_scale", e.force_scale},
          {"reference_scale", e.reference_scale},
          {"imbalance", e.imbalance},
          {"error", e.error}};
}

nlohmann::json tie_json(const tying::TyingInterface& ti, const InterfaceState& s) {
  return {{"name", ti.name},
          {"multiplier_nodes", ti.kept.size()},
          {"nodes_without_multiplier", ti.removed.size()},
          {"slave_faces", ti.slave_faces.size()},
          {"master_faces", ti.master_faces.size()},
          {"max_jump", s.max_jump},
          {"tying_force_on_slave", {s.slave_force.x(), s.slave_force.y(), s.slave_force.z()}}};
}

nlohmann::json contact_json(const contact::ContactInterface& ci, const contact::ContactState& s) {
  // Contact pressure range over the nodes that carry a force, and line traction range at the
  // active line nodes (null when there are none).
  double t_min = INFINITY, t_max = -INFINITY, l_min = INFINITY, l_max = -INFINITY;
  for (std::size_t j = 0; j < s.slave_nodes.size(); ++j) {
    if (s.carries_force[j]) {
      t_min = std::min(t_min, s.pressure[j]);
      t_max = std::max(t_max, s.pressure[j]);
    }
    if (!s.active[j]) continue;
    if (s.multiplier_class[j] == 2) {
      const double l = s.line_traction[j].dot(s.normal[j]);
      l_min = std::min(l_min, l);
      l_max = std::max(l_max, l);
    }
  }
  const auto finite = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
  };
  const std::array<Index, 4> n = ci.class_counts();
  return {{"name", ci.name()},
          {"formulation", std::string(contact::name(ci.formulation()))},
          {"slave_nodes", s.slave_nodes.size()},
          {"surface_nodes", n[1]},
          {"line_nodes", n[2]},
          {"point_nodes", n[3]},
          {"active_nodes", s.n_active},
          {"slave_contact_force", vec_json(s.total_slave_force)},
          {"master_contact_force", vec_json(s.total_master_force)},
          {"max_penetration", s.max_penetration},
          {"max_mortar_penetration", s.max_mortar_penetration},
          {"max_feature_penetration", s.max_feature_penetration},
          {"traction_min", finite(t_min)},
          {"traction_max", finite(t_max)},
          {"line_traction_min", finite(l_min)},
          {"line_traction_max", finite(l_max)},
          {"c_n", ci.c_n()}};
}

nlohmann::json check_json(const CheckResult& c) {
  return {{"name", c.name},       {"description", c.description}, {"measured", c.measured},
          {"expected", c.expect}, {"tolerance", c.tolerance},     {"n_values", c.n_values},
          {"passed", c.passed}};
}

nlohmann::json cutback_json(const solver::CutbackRecord& c) {
  return {{"step", c.step},
          {"from_time", c.from_time},
          {"failed_time", c.failed_time},
          {"old_increment", c.old_increment},
          {"new_increment", c.new_increment},
          {"reason", c.reason}};
}

nlohmann::json timings_json(const RunTimings& t) {
  return {{"setup", t.setup},
          {"assembly",
           {{"total", t.assembly},
            {"solid", t.solid_assembly},
            {"interfaces", t.interface_evaluation},
            {"condensation", t.condensation}}},
          {"linear_solver",
           {{"factorisation", t.factorisation},
            {"symbolic", t.symbolic},
            {"numeric", t.numeric},
            {"solve", t.linear_solve}}},
          {"output", t.output},
          {"other", t.other()},
          {"total", t.total},
          {"peak_memory_mb", t.peak_memory_mb}};
}

}  // namespace mortise::problem
