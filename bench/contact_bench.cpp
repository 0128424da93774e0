// Frictionless mortar contact: speed of one contact evaluation and of a whole Newton iteration.
//
//  * evaluate: ContactGeometry of an n x n quad4 slave surface on a finer, non-matching quad4
//    master surface (1.1 n x 1.1 n), touching, every slave node active with z = 1 along the
//    normal: nodal normals, search, segment-based integration, D, M, weighted gaps and their
//    complete linearisation (gap rows, contact stiffness). Counter: slave faces per second.
//    Second argument: the formulation (0 mortar, 1 point_line_surface: the slave face's rim
//    carries line multipliers, its corners point multipliers, the surface multipliers are
//    modified next to them). The ratio of the two is the cost of the line and point couplings
//    on the same surface (issue 10's goal: below 1.2).
//  * evaluate_faces: the same evaluation for other face types: tri3 (tet4 boxes), quad4 (hex8),
//    quad8 (hex20) and quad9 (hex27), with (linearize:1, every slave node flagged) and without
//    (linearize:0: no node flagged and z = 0: D, M and the weighted gaps only) the
//    linearisation; mortar formulation.
//    Counter: slave faces per second (tri3: two triangles per cell of the box's top).
//  * newton_iteration: the contact patch test (examples/contact_patch) refined to about 100k
//    equations: one InterfaceSystem::assemble (solid + contact, condensed dual multipliers) and
//    one factorisation + solve of the resulting system, against the factorisation + solve alone.
//    Counter: iteration time / linear-solve time.
// Run: build/release/bench/contact_bench (one thread for `evaluate`: OMP_NUM_THREADS=1).
#include <benchmark/benchmark.h>

#include <array>
#include <vector>

#include "mortise/base/timer.h"
#include "mortise/contact/contact_evaluation.h"
#include "mortise/contact/formulation.h"
#include "mortise/input/input_reader.h"
#include "mortise/mesh/box_generator.h"
#include "mortise/mesh/merge.h"
#include "mortise/mesh/topology.h"
#include "mortise/mortar/interface_points.h"
#include "mortise/problem/interface_system.h"
#include "mortise/problem/run.h"
#include "mortise/solver/linear_solver.h"

namespace {

using namespace mortise;

/// An n x n slave surface of `type` cells on a finer, non-matching 1.1 n x 1.1 n master surface,
/// touching, evaluated with every slave node flagged for linearisation or none.
void run_evaluate(benchmark::State& state, fem::CellType type, int n,
                  contact::Formulation formulation, bool linearize) {
  mesh::BoxSpec lower, upper;
  const Index m = static_cast<Index>(n + n / 10);
  lower.divisions = {m, m, 1};
  lower.min = Vec3(-0.05, -0.05, 0.0);
  lower.max = Vec3(1.05, 1.05, 0.1);
  lower.type = type;
  upper.divisions = {n, n, 1};
  upper.min = Vec3(0, 0, 0.1);
  upper.max = Vec3(1, 1, 0.2);
  upper.type = type;
  mesh::Mesh mesh;
  mesh::append_mesh(mesh, mesh::generate_box(lower), "lower.");
  mesh::append_mesh(mesh, mesh::generate_box(upper), "upper.");
  const mesh::SideSet* slave = mesh.find_side_set("upper.zmin");
  const mesh::SideSet* master = mesh.find_side_set("lower.zmax");
  contact::ContactSurfaces surfaces = contact::make_contact_surfaces(
      mesh::extract_surface(mesh, *slave).faces, mesh::extract_surface(mesh, *master).faces,
      mortar::MultiplierKind::dual, mesh.coordinates);
  contact::configure_formulation(surfaces, mesh, formulation, {});
  const Index ns = surfaces.n_slave();
  // Without linearisation: no node flagged and z = 0 (K_c = z . d(D, M)/du would need the
  // derivatives): D, M, the weighted gaps and normals only.
  const std::vector<Vec3> z(ns, linearize ? Vec3(0, 0, -1) : Vec3::Zero());
  const std::vector<char> flagged(ns, linearize ? 1 : 0);
  const std::vector<Vec3> axes(ns, Vec3::UnitX());
  contact::ContactGeometryOptions options;
  options.points.segment.degree =
      mortar::exact_cell_degree(surfaces.slave_faces, surfaces.master_faces);
  options.points.search.gap = 1.0 / n;
  std::size_t entries = 0;
  // The geometry and the workspace are kept between evaluations, as ContactInterface keeps
  // them across Newton iterations; one untimed evaluation first (the first Newton iteration's,
  // which sizes the buffers), so that every timed one is a later iteration's, also when
  // google-benchmark times a single iteration (n >= 64).
  contact::ContactWorkspace workspace;
  contact::ContactGeometry g;
  contact::evaluate_contact(surfaces, mesh.coordinates, z, flagged, axes, options, workspace, g);
  for (auto _ : state) {
    contact::evaluate_contact(surfaces, mesh.coordinates, z, flagged, axes, options, workspace, g);
    entries = g.K_c.size();
    benchmark::DoNotOptimize(g.gap.data());
  }
  const double faces = static_cast<double>(surfaces.slave_faces.size());
  state.counters["slave_faces"] = faces;
  state.counters["stiffness_entries"] = static_cast<double>(entries);
  state.counters["faces_per_s"] =
      benchmark::Counter(faces, benchmark::Counter::kIsIterationInvariantRate);
}

void evaluate(benchmark::State& state) {
  const auto formulation =
      state.range(1) == 0 ? contact::Formulation::mortar : contact::Formulation::point_line_surface;
  run_evaluate(state, fem::CellType::hex8, static_cast<int>(state.range(0)), formulation, true);
}
BENCHMARK(evaluate)
    ->ArgsProduct({{32, 64, 128}, {0, 1}})
    ->ArgNames({"n", "point_line_surface"})
    ->Unit(benchmark::kMillisecond);

/// Face types of evaluate_faces (argument `face`): the box cells whose faces they are.
constexpr std::array<fem::CellType, 4> face_cells = {fem::CellType::tet4, fem::CellType::hex8,
                                                     fem::CellType::hex20, fem::CellType::hex27};

void evaluate_faces(benchmark::State& state) {
  static constexpr std::array<const char*, 4> names = {"tri3", "quad4", "quad8", "quad9"};
  const auto face = static_cast<std::size_t>(state.range(0));
  state.SetLabel(names[face]);
  run_evaluate(state, face_cells[face], static_cast<int>(state.range(1)),
               contact::Formulation::mortar, state.range(2) != 0);
}
// face: 0 tri3, 1 quad4, 2 quad8, 3 quad9
BENCHMARK(evaluate_faces)
    ->ArgsProduct({{0, 1}, {16, 32, 64}, {0, 1}})
    ->ArgsProduct({{2, 3}, {4, 8, 16}, {0, 1}})
    ->ArgNames({"face", "n", "linearize"})
    ->Unit(benchmark::kMillisecond);

void newton_iteration(benchmark::State& state) {
  const std::string yaml = R"(
mesh:
  - name: lower
    box: {min: [0, 0, 0], max: [10, 10, 4], divisions: [40, 40, 16], element: hex8}
  - name: upper
    box: {min: [2.5, 2.5, 4], max: [7.5, 7.5, 8], divisions: [22, 22, 10], element: hex8}
sets:
  - {name: lower.free_top, from: lower.zmax, outside: {min: [2.5, 2.5, 3], max: [7.5, 7.5, 5]}}
materials:
  rubber: {model: neo_hooke, E: 1000, nu: 0.0}
bodies:
  lower: {blocks: [lower.box], material: rubber}
  upper: {blocks: [upper.box], material: rubber}
boundary_conditions:
  - {set: lower.zmin, components: [x, y, z], value: 0}
  - {set: upper.zmax, components: [x, y], value: 0}
loads:
  - {type: pressure, side_set: upper.zmax, value: 1.0}
  - {type: pressure, side_set: lower.free_top, value: 1.0}
interfaces:
  - {name: contact, type: contact, slave: upper.zmin, master: lower.zmax, formulation: mortar}
)";
  const input::ProblemConfig config = input::parse_problem(yaml, "contact_bench");
  const mesh::Mesh mesh = problem::build_mesh(config);
  problem::SolidModel model(mesh, problem::describe_model(config, mesh));
  problem::InterfaceSystem system(config, mesh, model);
  const fem::Vector x = system.initial_state();
  fem::Vector R, dx;
  fem::SparseMatrix K;
  solver::LinearSolver linear;
  system.assemble(1.0, x, R, &K);  // first assembly: patterns, symbolic analysis
  linear.factorize(K, system.tangent_is_symmetric());
  double assembly = 0, solve = 0;
  for (auto _ : state) {
    Timer a;
    system.assemble(1.0, x, R, &K);
    assembly += a.seconds();
    Timer s;
    linear.factorize(K, system.tangent_is_symmetric());
    linear.solve(R, dx);
    solve += s.seconds();
    benchmark::DoNotOptimize(dx.data());
  }
  const double iterations = static_cast<double>(state.iterations());
  state.counters["equations"] = static_cast<double>(system.n_dofs());
  state.counters["assembly_s"] = assembly / iterations;
  state.counters["linear_s"] = solve / iterations;
  state.counters["iteration_over_solve"] = (assembly + solve) / solve;
}
BENCHMARK(newton_iteration)->Iterations(2)->Unit(benchmark::kSecond);

}  // namespace
