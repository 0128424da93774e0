#include "mortise/problem/global_values.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>

#include "mortise/base/error.h"
#include "mortise/output/atomic_file.h"
#include "mortise/problem/checks.h"

namespace mortise::problem {

GlobalValuesCsv::GlobalValuesCsv(const std::filesystem::path& path,
                                 const input::ProblemConfig& config, const mesh::Mesh& mesh,
                                 const InterfaceSystem& system, int keep_steps)
    : path_(path) {
  for (const input::DirichletCondition& bc : config.boundary_conditions) {
    const bool seen = std::any_of(sets_.begin(), sets_.end(),
                                  [&](const ReactionSet& s) { return s.name == bc.set.name; });
    if (!seen) sets_.push_back({bc.set.name, nodes_of_set(mesh, bc.set)});
  }
  end_time_ = config.steps.end_time();
  std::string header = "step,time,load_factor,iterations,cutbacks";
  for (const ReactionSet& s : sets_)
    for (const char* c : {"x", "y", "z"}) header += fmt::format(",u_{}_{}", s.name, c);
  for (const ReactionSet& s : sets_)
    for (const char* c : {"x", "y", "z"}) header += fmt::format(",reaction_{}_{}", s.name, c);
  header += ",load_x,load_y,load_z,imbalance";
  for (const tying::TyingInterface& t : system.tying_interfaces())
    for (const char* c : {"x", "y", "z"}) header += fmt::format(",tie_{}_force_{}", t.name, c);
  for (const auto& c : system.contact_interfaces()) {
    header += fmt::format(",contact_{}_active", c->name());
    for (const char* side : {"slave", "master"})
      for (const char* k : {"x", "y", "z"})
        header += fmt::format(",contact_{}_{}_force_{}", c->name(), side, k);
    header +=
        fmt::format(",contact_{0}_max_penetration,contact_{0}_max_mortar_penetration", c->name());
  }
  std::string text = header + '\n';
  if (keep_steps >= 0) {
    // Restart: the header and the rows of the steps kept (a row of a later step, written before
    // the run that is continued stopped, is dropped).
    std::ifstream in(path);
    std::string line;
    if (in && std::getline(in, line)) {
      MORTISE_CHECK(line == header, "cannot restart: the columns of '{}' differ from this run's",
                    path.string());
      while (std::getline(in, line)) {
        const int step = std::atoi(line.c_str());
        if (step >= 0 && step <= keep_steps && line.find(',') != std::string::npos)
          text += line + '\n';
      }
    }
  }
  output::write_file_atomically(path, text, "globals.csv");
  out_.open(path, std::ios::app);
  MORTISE_CHECK(out_, "cannot write '{}'", path.string());
}

void GlobalValuesCsv::write_initial(const StepResults& results) {
  solver::StepRecord zero;
  zero.newton.iterations.resize(1);
  write(zero, results);
}

void GlobalValuesCsv::write(const solver::StepRecord& record, const StepResults& results) {
  std::string row =
      fmt::format("{},{:.17g},{:.17g},{},{}", record.step, record.time, record.time / end_time_,
                  record.newton.iterations.size() - 1, record.cutbacks);
  for (const ReactionSet& s : sets_) {  // the set's mean displacement
    double sum[3] = {0, 0, 0};
    for (Index n : s.nodes)
      for (int c = 0; c < 3; ++c) sum[c] += results.u[3 * n + c];
    const double count = std::max<double>(1.0, static_cast<double>(s.nodes.size()));
    row += fmt::format(",{:.17g},{:.17g},{:.17g}", sum[0] / count, sum[1] / count, sum[2] / count);
  }
  for (const ReactionSet& s : sets_) {
    double sum[3] = {0, 0, 0};
    for (Index n : s.nodes)
      for (int c = 0; c < 3; ++c) sum[c] += results.reactions[3 * n + c];
    row += fmt::format(",{:.17g},{:.17g},{:.17g}", sum[0], sum[1], sum[2]);
  }
  const Equilibrium& e = results.equilibrium;
  row += fmt::format(",{:.17g},{:.17g},{:.17g},{:.17g}", e.applied.x(), e.applied.y(),
                     e.applied.z(), e.imbalance);
  for (const InterfaceState& t : results.ties)
    row += fmt::format(",{:.17g},{:.17g},{:.17g}", t.slave_force.x(), t.slave_force.y(),
                       t.slave_force.z());
  for (const contact::ContactState& c : results.contacts) {
    row += fmt::format(",{}", c.n_active);
    for (const Vec3& f : {c.total_slave_force, c.total_master_force})
      row += fmt::format(",{:.17g},{:.17g},{:.17g}", f.x(), f.y(), f.z());
    row += fmt::format(",{:.17g},{:.17g}", c.max_penetration, c.max_mortar_penetration);
  }
  out_ << row << '\n';
  out_.flush();
  MORTISE_CHECK(out_, "cannot write '{}'", path_.string());
}

}  // namespace mortise::problem
