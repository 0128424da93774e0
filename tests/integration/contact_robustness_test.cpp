// Contact beyond the patch test: bodies that start apart and close the gap, a slave side sliding
// off the master's edge, and a master 10^4 times stiffer than the slave. Each runs through
// problem::run on small meshes and is judged from its checks and summary.json.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include <unistd.h>

#include "mortise/input/input_reader.h"
#include "mortise/problem/run.h"
#include "support/vtu_reader.h"

namespace mortise {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("mortise_contact_robust_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

struct Outcome {
  problem::RunResult result;
  nlohmann::json summary;
};

Outcome run_text(const std::string& name, const std::string& yaml) {
  const input::ProblemConfig config = input::parse_problem(yaml, name + ".yaml");
  problem::RunOptions options;
  options.output_directory = scratch(name);
  Outcome o;
  o.result = problem::run(config, options);
  std::ifstream in(*options.output_directory / "summary.json");
  if (in) o.summary = nlohmann::json::parse(in);
  return o;
}

const problem::CheckResult* find_check(const problem::RunResult& r, const std::string& name) {
  for (const auto& c : r.checks)
    if (c.name == name) return &c;
  return nullptr;
}

/// The contact interface entry of one step of summary.json.
const nlohmann::json& contact_of(const nlohmann::json& step) {
  for (const auto& i : step["interfaces"])
    if (i.contains("active_nodes")) return i;
  static const nlohmann::json none;
  return none;
}

void expect_checks_pass(const problem::RunResult& r) {
  for (const auto& c : r.checks)
    EXPECT_TRUE(c.passed) << c.name << ": " << c.description << " measured " << c.measured
                          << " expected " << c.expect << " tol " << c.tolerance;
}

// Two blocks of the same 5 x 5 footprint, non-matching meshes (upper 7 x 7, lower 4 x 4 cells
// across), the upper one starting 0.01 above the lower one. nu = 0 and the upper top held in x
// and y: closing the gap by a prescribed u_z on the upper top gives a uniform uniaxial state.
TEST(ContactRobustness, BodiesThatStartApartComeIntoContact) {
  const std::string yaml = R"(mesh:
  - name: lower
    box: {min: [2.5, 2.5, 0], max: [7.5, 7.5, 4], divisions: [4, 4, 3], element: hex8}
  - name: upper
    box: {min: [2.5, 2.5, 4.01], max: [7.5, 7.5, 8.01], divisions: [7, 7, 3], element: hex8}
materials:
  rubber: {model: neo_hooke, E: 1000, nu: 0.0}
bodies:
  lower: {blocks: [lower.box], material: rubber}
  upper: {blocks: [upper.box], material: rubber}
boundary_conditions:
  - {set: lower.zmin, components: [x, y, z], value: 0}
  - {set: upper.zmax, components: [x, y], value: 0}
  - {set: upper.zmax, components: [z], value: -0.02}
interfaces:
  - {name: contact, type: contact, slave: upper.zmin, master: lower.zmax}
steps: {end_time: 1.0, n_steps: 4}
solver:
  newton: {residual_rel: 1.0e-12, residual_abs: 1.0e-11}
checks:
  - {name: szz_min, quantity: stress, component: zz, body: upper, reduction: min, expect: 0,
     abs_tol: 1.0e30}
  - {name: szz_max, quantity: stress, component: zz, body: upper, reduction: max, expect: 0,
     abs_tol: 1.0e30}
  - {name: szz_lower_min, quantity: stress, component: zz, body: lower, reduction: min,
     expect: 0, abs_tol: 1.0e30}
  - {name: szz_lower_max, quantity: stress, component: zz, body: lower, reduction: max,
     expect: 0, abs_tol: 1.0e30}
  - {name: traction_min, quantity: contact_traction, component: normal, interface: contact,
     reduction: min, expect: 0, abs_tol: 1.0e30}
  - {name: traction_max, quantity: contact_traction, component: normal, interface: contact,
     reduction: max, expect: 0, abs_tol: 1.0e30}
  - {name: no_penetration, quantity: normal_gap, interface: contact, reduction: max_abs,
     expect: 0, abs_tol: 1.0e-8}
)";
  const Outcome o = run_text("apart", yaml);
  ASSERT_TRUE(o.result.completed) << o.result.failure;
  EXPECT_EQ(o.result.exit_code, problem::exit_ok);
  expect_checks_pass(o.result);
  const nlohmann::json& steps = o.summary["steps"];
  ASSERT_EQ(steps.size(), 4u);
  // Step 1 (u_z = -0.005) leaves a gap of 0.005: nothing touches.
  EXPECT_EQ(contact_of(steps[0])["active_nodes"], 0) << steps[0].dump();
  EXPECT_EQ(contact_of(steps.back())["slave_nodes"], 64);
  EXPECT_EQ(contact_of(steps.back())["active_nodes"], 64) << steps.back().dump();
  // Uniform uniaxial compression in both blocks, the contact traction equal to it.
  const auto* lo = find_check(o.result, "szz_min");
  const auto* hi = find_check(o.result, "szz_max");
  ASSERT_TRUE(lo && hi);
  EXPECT_LT(hi->measured, 0.0);
  EXPECT_LE(hi->measured - lo->measured, 1e-8 * std::abs(lo->measured))
      << lo->measured << " .. " << hi->measured;
  const auto* llo = find_check(o.result, "szz_lower_min");
  const auto* lhi = find_check(o.result, "szz_lower_max");
  ASSERT_TRUE(llo && lhi);
  EXPECT_LE(lhi->measured - llo->measured, 1e-8 * std::abs(llo->measured));
  const auto* tlo = find_check(o.result, "traction_min");
  const auto* thi = find_check(o.result, "traction_max");
  ASSERT_TRUE(tlo && thi);
  EXPECT_GT(tlo->measured, 0.0);
  EXPECT_LE(thi->measured - tlo->measured, 1e-8 * thi->measured);
}

// A 1 x 1 block pressed 0.01 into a 4 x 4 one near its edge x = 4 and pushed 0.9 in x over 6
// steps by its top (held in y; frictionless, so the lateral motion must be prescribed): its
// bottom nodes at x = 3.5 and 3.75 leave the master. u_z is held from the start (ramp: false)
// and the first step already slides.
void slide_off_the_master_edge(const std::string& formulation) {
  const bool mortar = formulation == "mortar";
  const std::string yaml = std::string(R"(mesh:
  - name: lower
    box: {min: [0, 0, 0], max: [4, 4, 2], divisions: [4, 4, 2], element: hex8}
  - name: upper
    box: {min: [2.5, 1.5, 2], max: [3.5, 2.5, 3], divisions: [4, 4, 2], element: hex8}
materials:
  m: {model: neo_hooke, E: 100, nu: 0.3}
bodies:
  lower: {blocks: [lower.box], material: m}
  upper: {blocks: [upper.box], material: m}
boundary_conditions:
  - {set: lower.zmin, components: [x, y, z], value: 0}
  - {set: upper.zmax, components: [y], value: 0}
  - {set: upper.zmax, components: [z], value: -0.01, ramp: false}
  - {set: upper.zmax, components: [x], value: {table: [[0, 0], [1, 0.9]]}}
interfaces:
  - {name: contact, type: contact, slave: upper.zmin, master: lower.zmax, formulation: )") +
                           formulation + R"(}
steps: {end_time: 1.0, n_steps: 6}
solver:
  newton: {residual_rel: 1.0e-10, residual_abs: 1.0e-10}
)";
  const Outcome o = run_text("slide_" + formulation, yaml);
  ASSERT_TRUE(o.result.completed) << o.result.failure;
  EXPECT_EQ(o.result.exit_code, problem::exit_ok);
  const nlohmann::json& steps = o.summary["steps"];
  ASSERT_EQ(steps.size(), 6u);
  std::vector<int> active;
  for (const auto& s : steps) {
    const nlohmann::json& c = contact_of(s);
    active.push_back(c["active_nodes"].get<int>());
    // No penetration of the mortar constraint at the active nodes; the nodes themselves may
    // penetrate a little where faces overlap the master's edge only partly (7.8e-5 with mortar,
    // 1.7e-4 with point_line_surface, h = 0.25).
    EXPECT_LE(c["max_mortar_penetration"].get<double>(), 1e-8) << s.dump();
    EXPECT_LE(c["max_penetration"].get<double>(), 1e-3) << s.dump();
    EXPECT_GT(c["active_nodes"].get<int>(), 0) << s.dump();
  }
  // Mortar: all slave nodes in contact after the first step, and nodes that leave the master
  // become inactive: the count never rises and ends below 25. point_line_surface measures the
  // vertices and rim nodes pointwise: under the compressed block's bulge the four corners lift
  // by about 1.7e-4 (weighted mortar gaps average that out), so only the surface nodes are
  // certain to be active.
  if (mortar) {
    EXPECT_EQ(active.front(), 25) << "all slave nodes in contact after the first step";
    for (std::size_t i = 1; i < active.size(); ++i) EXPECT_LE(active[i], active[i - 1]);
  } else {
    EXPECT_GE(active.front(), 9) << "the surface nodes in contact after the first step";
  }
  EXPECT_LT(active.back(), 25);
  // At the end (slave columns at x = 3.4, 3.65, 3.9, 4.15, 4.4; master edge x = 4): a node whose
  // faces all lie beyond the edge (x > 4.25) has no master and is inactive; one whose faces are
  // all over the master (x < 3.75) is active and does not penetrate. The column at 3.9 has a
  // face overlapping the edge, the one at 4.15 a face partly over the master: either state.
  fs::path last;
  for (const auto& f : fs::directory_iterator(o.result.output_directory))
    if (f.path().filename().string().rfind("interface_contact_", 0) == 0 &&
        f.path().extension() == ".vtu" && (last.empty() || f.path() > last))
      last = f.path();
  ASSERT_FALSE(last.empty());
  const output::VtuFile vtu = output::read_vtu(last);
  const output::VtuArray* u = vtu.find_point_array("displacement");
  const output::VtuArray* status = vtu.find_point_array("contact_status");
  const output::VtuArray* gap = vtu.find_point_array("mortar_gap");  // what the constraint sees
  const output::VtuArray* mclass = vtu.find_point_array("multiplier_class");
  ASSERT_TRUE(u && status && gap && mclass);
  int n_off = 0, n_on = 0;
  for (Index k = 0; k < vtu.n_points(); ++k) {
    const double x = vtu.points[3 * k] + u->values[3 * k];
    const bool is_active = status->int_values[k] == 1;
    if (x > 4.25) {
      ++n_off;
      EXPECT_FALSE(is_active) << "node " << k << " at x = " << x << " left the master";
    }
    if (x < 3.75) {
      ++n_on;
      if (mortar || mclass->int_values[k] == 1) {
        EXPECT_TRUE(is_active) << "node " << k << " at x = " << x << " is over the master";
      } else if (!is_active) {  // a lifted rim or corner node (point_line_surface)
        EXPECT_GT(gap->values[k], 0.0) << "node " << k << " at x = " << x;
      }
    }
    if (is_active) {
      EXPECT_GE(gap->values[k], -1e-8) << "node " << k << " at x = " << x;
    }
  }
  EXPECT_EQ(n_off, 5);
  EXPECT_EQ(n_on, 10);
}

TEST(ContactRobustness, SlaveNodesSlideOffTheMasterEdge) {
  slide_off_the_master_edge("mortar");
}

// The same with point, line and surface multipliers (the slave block's rim as line and point
// nodes). The default, auto, is mortar here: the slave face lies on the master (issue 25).
TEST(ContactRobustness, SlaveNodesSlideOffTheMasterEdgePointLineSurface) {
  slide_off_the_master_edge("point_line_surface");
}

// The contact patch test with the lower block 10^4 times stiffer (E = 1e7): still exact.
TEST(ContactRobustness, MasterTenThousandTimesStiffer) {
  const std::string yaml = R"(mesh:
  - name: lower
    box: {min: [0, 0, 0], max: [10, 10, 4], divisions: [8, 8, 3], element: hex8}
  - name: upper
    box: {min: [2.5, 2.5, 4], max: [7.5, 7.5, 8], divisions: [7, 7, 3], element: hex8}
sets:
  - {name: lower.free_top, from: lower.zmax, outside: {min: [2.5, 2.5, 3], max: [7.5, 7.5, 5]}}
materials:
  rubber: {model: neo_hooke, E: 1000, nu: 0.0}
  steel: {model: neo_hooke, E: 1.0e7, nu: 0.0}
bodies:
  lower: {blocks: [lower.box], material: steel}
  upper: {blocks: [upper.box], material: rubber}
boundary_conditions:
  - {set: lower.zmin, components: [x, y, z], value: 0}
  - {set: upper.zmax, components: [x, y], value: 0}
loads:
  - {type: pressure, side_set: upper.zmax, value: 1.0}
  - {type: pressure, side_set: lower.free_top, value: 1.0}
interfaces:
  - {name: contact, type: contact, slave: upper.zmin, master: lower.zmax}
steps: {end_time: 1.0, n_steps: 2}
solver:
  # The stiff block's internal forces are 10^4 times larger: its round-off floor of the residual
  # is about 3e-8, so the residual test is relaxed and the increment test decides.
  newton: {residual_rel: 1.0e-12, residual_abs: 1.0e-6, increment_rel: 1.0e-12}
checks:
  - {name: sigma_zz_upper, quantity: stress, component: zz, body: upper, at: quadrature_points,
     expect: -1.0, rel_tol: 1.0e-8}
  - {name: sigma_zz_lower, quantity: stress, component: zz, body: lower, at: quadrature_points,
     expect: -1.0, rel_tol: 1.0e-8}
  - {name: traction, quantity: contact_traction, component: normal, interface: contact,
     expect: 1.0, rel_tol: 1.0e-8}
  - {name: all_active, quantity: active_nodes, interface: contact, expect: 64, abs_tol: 0}
  - {name: no_penetration, quantity: normal_gap, interface: contact, reduction: max_abs,
     expect: 0, abs_tol: 1.0e-8}
)";
  const Outcome o = run_text("stiff", yaml);
  ASSERT_TRUE(o.result.completed) << o.result.failure;
  EXPECT_EQ(o.result.exit_code, problem::exit_ok);
  ASSERT_EQ(o.result.checks.size(), 5u);
  expect_checks_pass(o.result);
}

// Issue 25: a soft punch (E = 10, 3 x 3 x 2 hex8) pressed 0.02 into a stiff block (E = 1e5,
// 6 x 6 x 2), its top held laterally. The default formulation must be as good as mortar on this
// face-to-face contact: every slave node in contact and a nodal penetration (summary.json
// max_penetration, the signed distance along the master's normal field) within 1.5 x
// mortar's (2.5e-7). Before, `auto` chose point_line_surface for the punch's rim: only the 4
// inner nodes were active, the rim and corners lifted by 0.66e-3 and 2.59e-3, the inner nodes
// penetrated by 1.31e-3, and the contact pressure was a uniform 0.437 (mortar: 0.386 at the
// corners to 0.468 at the centre).
TEST(ContactRobustness, SoftPunchDefaultFormulationAsGoodAsMortar) {
  const auto punch = [](const std::string& formulation) {
    return std::string(R"(mesh:
  - name: base
    box: {min: [0, 0, 0], max: [2, 2, 1], divisions: [6, 6, 2], element: hex8}
  - name: punch
    box: {min: [0.5, 0.5, 1], max: [1.5, 1.5, 1.5], divisions: [3, 3, 2], element: hex8}
materials:
  stiff: {model: neo_hooke, E: 1.0e5, nu: 0.3}
  soft: {model: neo_hooke, E: 10, nu: 0.3}
bodies:
  base: {blocks: [base.box], material: stiff}
  punch: {blocks: [punch.box], material: soft}
boundary_conditions:
  - {set: base.zmin, components: [x, y, z], value: 0}
  - {set: punch.zmax, components: [x, y], value: 0}
  - {set: punch.zmax, components: [z], value: -0.02}
interfaces:
  - {name: contact, type: contact, slave: punch.zmin, master: base.zmax, formulation: )") +
           formulation + R"(}
steps: {end_time: 1.0, n_steps: 2}
)";
  };
  const Outcome by_default = run_text("punch_auto", punch("auto"));
  const Outcome by_mortar = run_text("punch_mortar", punch("mortar"));
  for (const Outcome* o : {&by_default, &by_mortar}) {
    ASSERT_TRUE(o->result.completed) << o->result.failure;
    EXPECT_EQ(o->result.exit_code, problem::exit_ok);
    ASSERT_EQ(o->summary["steps"].size(), 2u);
  }
  const nlohmann::json& a = contact_of(by_default.summary["steps"].back());
  const nlohmann::json& m = contact_of(by_mortar.summary["steps"].back());
  EXPECT_EQ(a["slave_nodes"], 16);
  EXPECT_EQ(a["active_nodes"], 16) << a.dump();
  EXPECT_EQ(m["active_nodes"], 16) << m.dump();
  const double pen_a = a["max_penetration"].get<double>();
  const double pen_m = m["max_penetration"].get<double>();
  EXPECT_GT(pen_m, 0.0);
  EXPECT_LT(pen_m, 1e-6);
  EXPECT_LE(pen_a, 1.5 * pen_m) << "default " << pen_a << ", mortar " << pen_m;
  // The pressure is not uniform (higher at the centre than at the corners) with either.
  for (const nlohmann::json* c : {&a, &m})
    EXPECT_LT((*c)["traction_min"].get<double>(), 0.9 * (*c)["traction_max"].get<double>())
        << c->dump();
}

// Issue 25: examples/edge_contact with the plate elastic (its top not held): the cube's edge
// presses a groove into the plate along the plate's diagonal. The line nodes' normals came from
// each node's own closest master point, which is not unique in the groove (its two flanks are
// equally near); the normal jumped between them from one iterate to the next and Newton cycled
// (the default did not get past t = 0.122). Their normals are now integrated along the edge:
// every step converges, without a cutback, quadratically, with the loads in balance.
TEST(ContactRobustness, EdgePressedIntoAnElasticPlateConverges) {
  const Outcome o = run_text("edge_elastic_plate", R"(mesh:
  - name: cube
    box: {min: [-1, -1, -1], max: [1, 1, 1], divisions: [4, 4, 4], element: hex8}
    transforms:
      - {rotate: {axis: [1, 0, 0], angle: 45}}
      - {rotate: {axis: [0, 0, 1], angle: 45}}
      - {translate: [0, 0, 1.4371135623730951]}
  - name: plate
    box: {min: [-0.75, -0.75, -0.5], max: [0.75, 0.75, 0], divisions: [6, 6, 2], element: hex8}
materials:
  steel: {model: neo_hooke, E: 2.25e6, nu: 0.0}
bodies:
  cube: {blocks: [cube.box], material: steel}
  plate: {blocks: [plate.box], material: steel}
boundary_conditions:
  - {set: plate.zmin, components: [x, y, z], value: 0}
  - {set: cube.ymax, components: [x, y], value: 0}
  - {set: cube.zmax, components: [x, y], value: 0}
  - {set: cube.ymax, components: [z], value: -0.2}
  - {set: cube.zmax, components: [z], value: -0.2}
interfaces:
  - {name: edge, type: contact, slave: [cube.ymin, cube.zmin], master: plate.zmax}
steps: {end_time: 1.0, n_steps: 12}
solver:
  newton: {residual_rel: 1.0e-10, residual_abs: 1.0e-5}
checks:
  - {name: balance, quantity: equilibrium, expect: 0, abs_tol: 1.0e-10}
)");
  ASSERT_TRUE(o.result.completed) << o.result.failure;
  EXPECT_EQ(o.result.exit_code, problem::exit_ok);
  ASSERT_EQ(o.summary["steps"].size(), 12u);
  EXPECT_TRUE(o.summary["cutbacks"].empty()) << o.summary["cutbacks"].dump();
  for (const auto& step : o.summary["steps"])
    EXPECT_LE(step["iterations"].size(), 6u) << "step at t = " << step["time"];
  const nlohmann::json& c = contact_of(o.summary["steps"].back());
  EXPECT_EQ(c["formulation"], "point_line_surface");
  EXPECT_EQ(c["active_nodes"], 3) << c.dump();
  EXPECT_GT(c["slave_contact_force"][2].get<double>(), 2e5);
  // Along the straight edge the line load varies by 1.5 % (4.5 % at the issue's filing).
  const double lo = c["line_traction_min"].get<double>(), hi = c["line_traction_max"].get<double>();
  EXPECT_LT(hi - lo, 0.03 * hi) << c.dump();
}

}  // namespace
}  // namespace mortise
