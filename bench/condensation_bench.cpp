// Tie condensation against the element assembly it follows: two hex8 blocks tied over a face
// (lower (1.1 n)^2 x 4 cells, upper n^2 x 4, non-matching), SVK. `assembly/n` is one
// SolidModel::assemble (residual + tangent, node-blocked pattern built once), `condensation/n`
// one K_r = T^T K T of that tangent (TieCondensation::reduce, planned once) and R_r = T^T R.
// Their ratio is what a tied Newton iteration pays for the condensation.
// Run: OMP_NUM_THREADS=1 build/release/bench/condensation_bench
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "mortise/mechanics/material_registry.h"
#include "mortise/mesh/box_generator.h"
#include "mortise/mesh/merge.h"
#include "mortise/problem/solid_model.h"
#include "mortise/solver/tie_condensation.h"
#include "mortise/tying/tying_interface.h"

namespace {

using namespace mortise;

struct Tied {
  mesh::Mesh mesh;
  std::unique_ptr<problem::SolidModel> model;
  std::unique_ptr<solver::TieCondensation> condensation;
  fem::Vector u, R;
  fem::SparseMatrix K;

  explicit Tied(int n) {
    mesh::BoxSpec lower, upper;
    const Index m = static_cast<Index>(n + n / 10);
    lower.divisions = {m, m, 4};
    lower.max = Vec3(1, 1, 0.4);
    upper.divisions = {n, n, 4};
    upper.min = Vec3(0, 0, 0.4);
    upper.max = Vec3(1, 1, 0.8);
    mesh::append_mesh(mesh, mesh::generate_box(lower), "lower.");
    mesh::append_mesh(mesh, mesh::generate_box(upper), "upper.");
    problem::SolidModelDescription d;
    const auto svk =
        mechanics::make_material("saint_venant_kirchhoff", {{"E", 100.0}, {"nu", 0.3}});
    d.blocks = {{0, svk, 0}, {1, svk, 1}};
    model = std::make_unique<problem::SolidModel>(mesh, d);
    tying::TyingSpec spec;
    spec.name = "tie";
    spec.slave = {mesh.find_side_set("upper.zmin")};
    spec.master = {mesh.find_side_set("lower.zmax")};
    const tying::TyingInterface ti = tying::build_tying_interface(mesh, spec, {});
    std::vector<solver::TieTerm> terms;
    for (const tying::NodeTie& t : ti.ties)
      for (int k = 0; k < 3; ++k)
        terms.push_back({3 * t.slave + k, 3 * t.other + k, t.coefficient});
    condensation = std::make_unique<solver::TieCondensation>(model->n_dofs(), terms);
    condensation->prepare(model->pattern());
    u = fem::Vector::Constant(model->n_dofs(), 1e-3);
    K = model->pattern();
    model->assemble(0.5, u, R, &K);
  }
};

void assembly(benchmark::State& state) {
  Tied t(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    t.model->assemble(0.5, t.u, t.R, &t.K);
    benchmark::DoNotOptimize(t.K.valuePtr());
  }
  state.counters["dofs"] = static_cast<double>(t.model->n_dofs());
  state.counters["nnz_K"] = static_cast<double>(t.K.nonZeros());
}

void condensation(benchmark::State& state) {
  Tied t(static_cast<int>(state.range(0)));
  fem::SparseMatrix K_r = t.condensation->reduced_pattern();
  fem::Vector R_r;
  for (auto _ : state) {
    t.condensation->reduce(t.K, K_r);
    t.condensation->reduce(t.R, R_r);
    benchmark::DoNotOptimize(K_r.valuePtr());
  }
  state.counters["dofs"] = static_cast<double>(t.model->n_dofs());
  state.counters["nnz_K"] = static_cast<double>(t.K.nonZeros());
  state.counters["nnz_K_r"] = static_cast<double>(K_r.nonZeros());
}

}  // namespace

BENCHMARK(assembly)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMillisecond);
BENCHMARK(condensation)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMillisecond);
