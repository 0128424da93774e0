// Contact answers a user can trust (issue 25): reactions that include the interface forces on
// supported nodes, so that loads and reactions balance in every run; no body passing through
// another with exit 0; master sides that face the wrong way reported; two interfaces sharing
// slave nodes handled or refused. Each case is a small whole run through problem::run.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "run_text.h"

namespace mortise {
namespace {

using run_text::Outcome;
using ::testing::HasSubstr;

/// A soft punch (1 x 1 x 0.5, 3 x 3 x 2 hex8) over a block (2 x 2 x 1, 6 x 6 x 2), `above` apart,
/// its top held laterally and moved down by `move`; `extra` is appended to the contact interface
/// and `supports` to the boundary conditions.
std::string punch(double above, double move, const std::string& master = "base.zmax",
                  const std::string& extra = "", const std::string& supports = "",
                  int n_steps = 1) {
  return fmt::format(R"(mesh:
  - name: base
    box: {{min: [0, 0, 0], max: [2, 2, 1], divisions: [6, 6, 2], element: hex8}}
  - name: punch
    box: {{min: [0.5, 0.5, {0}], max: [1.5, 1.5, {1}], divisions: [3, 3, 2], element: hex8}}
materials:
  stiff: {{model: neo_hooke, E: 1.0e3, nu: 0.3}}
  soft: {{model: neo_hooke, E: 10, nu: 0.3}}
bodies:
  base: {{blocks: [base.box], material: stiff}}
  punch: {{blocks: [punch.box], material: soft}}
boundary_conditions:
  - {{set: base.zmin, components: [x, y, z], value: 0}}
  - {{set: punch.zmax, components: [x, y], value: 0}}
  - {{set: punch.zmax, components: [z], value: {2}}}
{5}interfaces:
  - {{name: contact, type: contact, slave: punch.zmin, master: {3}{4}}}
steps: {{n_steps: {6}}}
solver:
  newton: {{residual_rel: 1.0e-12, residual_abs: 1.0e-12}}
)",
                     1.0 + above, 1.5 + above, move, master, extra, supports, n_steps);
}

/// Every step's loads and reactions balance to `tol` of the largest force of the run.
void expect_balanced(const Outcome& o, double tol = 1e-10) {
  double scale = 0, worst = 0;
  for (const auto& step : o.summary["steps"]) {
    scale = std::max(scale, step["equilibrium"]["force_scale"].get<double>());
    worst = std::max(worst, step["equilibrium"]["imbalance"].get<double>());
  }
  EXPECT_GT(scale, 0.0);
  EXPECT_LE(worst, tol * scale) << "imbalance " << worst << " of forces " << scale;
}

// The block's top (the master side) is held too: every master node is prescribed, and the
// contact force is carried by the support there. Before, the reactions left it out (0 on the
// block while the punch's top carried the whole force).
TEST(ContactTrust, ReactionsIncludeTheContactForceOnASupportedMasterSide) {
  for (const std::string solution : {"condensation", "saddle_point"})
    for (const std::string formulation : {"mortar", "point_line_surface"}) {
      const std::string extra = ", formulation: " + formulation + ", solution: " + solution;
      const Outcome o =
          run_text::run("held_master_" + solution + "_" + formulation,
                        punch(0.0, -0.02, "base.zmax", extra,
                              "  - {set: base.zmax, components: [x, y, z], value: 0}\n", 2));
      ASSERT_EQ(o.result.exit_code, problem::exit_ok) << o.result.failure;
      const std::size_t last = o.rows.size() - 1;
      const double top = o.global(last, "reaction_punch.zmax_z");
      const double held = o.global(last, "reaction_base.zmax_z");
      const double bottom = o.global(last, "reaction_base.zmin_z");
      const double contact = o.global(last, "contact_contact_master_force_z");
      EXPECT_LT(top, -1e-3) << solution << " " << formulation;
      // The held top carries the master's contact force (the support pushes back against it),
      // the bottom nothing.
      EXPECT_NEAR(held, -contact, 1e-10 * std::abs(contact)) << solution << " " << formulation;
      EXPECT_NEAR(bottom, 0.0, 1e-10 * std::abs(contact));
      EXPECT_NEAR(held + top, 0.0, 1e-10 * std::abs(top)) << solution << " " << formulation;
      expect_balanced(o);
    }
}

// A tie whose slave rim lies on a symmetry plane (its nodes there carry no multiplier): the
// tying force on them is part of the plane's reaction.
TEST(ContactTrust, ReactionsIncludeTheTyingForceAtSupportedCrosspoints) {
  for (const std::string solution : {"condensation", "saddle_point"}) {
    const Outcome o = run_text::run("tie_" + solution, fmt::format(R"(mesh:
  - name: lower
    box: {{min: [0, 0, 0], max: [1, 1, 1], divisions: [3, 3, 3], element: hex8}}
  - name: upper
    box: {{min: [0, 0, 1], max: [1, 1, 2], divisions: [4, 4, 2], element: hex8}}
materials:
  steel: {{model: saint_venant_kirchhoff, E: 1000, nu: 0.3}}
bodies:
  lower: {{blocks: [lower.box], material: steel}}
  upper: {{blocks: [upper.box], material: steel}}
boundary_conditions:
  - {{set: lower.zmin, components: [z], value: 0}}
  - {{set: lower.xmin, components: [x], value: 0}}
  - {{set: upper.xmin, components: [x], value: 0}}
  - {{set: lower.ymin, components: [y], value: 0}}
  - {{set: upper.ymin, components: [y], value: 0}}
loads:
  - {{type: traction, side_set: upper.zmax, vector: [3, 0, 10]}}
interfaces:
  - {{name: tie, type: tying, slave: upper.zmin, master: lower.zmax, solution: {}}}
solver:
  newton: {{residual_rel: 1.0e-12, residual_abs: 1.0e-12}}
)",
                                                                   solution));
    ASSERT_EQ(o.result.exit_code, problem::exit_ok) << o.result.failure;
    ASSERT_EQ(o.rows.size(), 2u);  // t = 0 and the step
    EXPECT_NEAR(o.global(1, "load_x"), 3.0, 1e-12);
    EXPECT_NEAR(o.global(1, "load_z"), 10.0, 1e-12);
    // The x load is held by the two xmin planes together, the z load by the bottom.
    EXPECT_NEAR(o.global(1, "reaction_lower.xmin_x") + o.global(1, "reaction_upper.xmin_x"), -3.0,
                1e-9)
        << solution;
    EXPECT_NEAR(o.global(1, "reaction_lower.zmin_z"), -10.0, 1e-9) << solution;
    expect_balanced(o);
  }
}

// Before: moved 0.5 down from 0.05 above in one step, the punch ended inside the block with no
// active node and exit 0. The step that ends with bodies overlapping now fails and is cut back
// until the contact search finds the contact.
TEST(ContactTrust, APunchMovedFarInOneStepDoesNotPassThrough) {
  const Outcome o =
      run_text::run("through", punch(0.05, -0.5, "base.zmax", ", formulation: mortar"));
  ASSERT_EQ(o.result.exit_code, problem::exit_ok) << o.result.failure;
  ASSERT_GE(o.summary["cutbacks"].size(), 1u);
  EXPECT_THAT(o.summary["cutbacks"][0]["reason"].get<std::string>(),
              HasSubstr("the bodies overlap"));
  const auto& contact = o.summary["interfaces"][0];
  EXPECT_EQ(contact["active_nodes"].get<int>(), 16);
  // The punch is compressed by 90 %: its nodes sink into the block by less than the warning
  // threshold, 0.01 x its face size.
  EXPECT_LT(contact["max_penetration"].get<double>(), 0.01 / 3.0);
  expect_balanced(o);
}

// Bodies that end a step overlapping however small the step (here a master side on the far side
// of the block, which the punch enters through the block's top): the run stops with exit 2 and
// a message naming the node, where it is and how deep.
TEST(ContactTrust, OverlappingBodiesStopTheRunNamingTheNode) {
  const Outcome o = run_text::run("far_side", punch(0.05, -0.3, "base.xmin"));
  EXPECT_EQ(o.result.exit_code, problem::exit_not_converged);
  EXPECT_THAT(o.result.failure, HasSubstr("the bodies overlap"));
  EXPECT_THAT(o.result.failure, HasSubstr("behind the master side 'base.xmin'"));
  EXPECT_THAT(o.result.failure, HasSubstr("slave node"));
  // The steps before are kept.
  EXPECT_EQ(o.summary["status"], "not_converged");
}

// A master side behind which the slave starts (the block's bottom named for a punch on its top)
// is an input error.
TEST(ContactTrust, ASlaveStartingBehindTheMasterSideIsAnInputError) {
  try {
    run_text::run("behind", punch(0.05, -0.1, "base.zmin"));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("lies 1.05 behind the master side 'base.zmin'"));
    EXPECT_THAT(e.what(), HasSubstr("max_initial_penetration"));
  }
}

/// The punch pressed down and against a wall beside it: two contact pairs whose slave sides (the
/// punch's bottom and its side) share the punch's bottom edge.
std::string punch_and_wall(const std::string& solution) {
  return fmt::format(R"(mesh:
  - name: base
    box: {{min: [0, 0, 0], max: [2, 2, 1], divisions: [6, 6, 2], element: hex8}}
  - name: wall
    box: {{min: [0.1, 0.5, 1.0], max: [0.5, 1.5, 1.6], divisions: [2, 3, 3], element: hex8}}
  - name: punch
    box: {{min: [0.52, 0.5, 1.0], max: [1.5, 1.5, 1.5], divisions: [3, 3, 2], element: hex8}}
materials:
  stiff: {{model: neo_hooke, E: 1.0e3, nu: 0.3}}
  soft: {{model: neo_hooke, E: 10, nu: 0.3}}
bodies:
  base: {{blocks: [base.box], material: stiff}}
  wall: {{blocks: [wall.box], material: stiff}}
  punch: {{blocks: [punch.box], material: soft}}
boundary_conditions:
  - {{set: base.zmin, components: [x, y, z], value: 0}}
  - {{set: wall.xmin, components: [x, y, z], value: 0}}
  - {{set: punch.zmax, components: [y], value: 0}}
  - {{set: punch.zmax, components: [x], value: -0.05}}
  - {{set: punch.zmax, components: [z], value: -0.02}}
interfaces:
  - {{name: bottom, type: contact, slave: punch.zmin, master: base.zmax, formulation: mortar{0}}}
  - {{name: side, type: contact, slave: punch.xmin, master: wall.xmax, formulation: mortar{0}}}
steps: {{n_steps: 2}}
solver:
  newton: {{residual_rel: 1.0e-12, residual_abs: 1.0e-11}}
)",
                     solution);
}

TEST(ContactTrust, CondensedInterfacesSharingSlaveNodesAreRefused) {
  try {
    run_text::run("shared_condensed", punch_and_wall(""));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("contact interfaces 'bottom' and 'side' share 4 slave node"));
    EXPECT_THAT(e.what(), HasSubstr("saddle_point"));
  }
}

TEST(ContactTrust, SaddlePointInterfacesSharingSlaveNodesBalance) {
  const Outcome o = run_text::run("shared_saddle", punch_and_wall(", solution: saddle_point"));
  ASSERT_EQ(o.result.exit_code, problem::exit_ok) << o.result.failure;
  const auto& step = o.summary["steps"].back();
  for (const auto& i : step["interfaces"]) EXPECT_GT(i["active_nodes"].get<int>(), 0) << i;
  expect_balanced(o);
}

}  // namespace
}  // namespace mortise
