// What input interfaces become before they are built (interface_specs.h): a block of E = 1 on a
// block of E = 3, in contact, with a cap tied on top. The contact spec carries the sides and the
// reference modulus E* = (1/E_s + 1/E_m)^-1 = 0.75; the tie's constrained nodes are the supported
// nodes and the other interface's nodes, never its own; an unknown side set is an input error
// naming the interface's key.
#include "mortise/problem/interface_specs.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "mortise/base/error.h"
#include "mortise/input/input_reader.h"
#include "mortise/problem/run.h"

namespace mortise::problem {
namespace {

constexpr const char* yaml = R"(
title: "interface specs"
mesh:
  - name: lower
    box: {min: [0, 0, 0], max: [2, 2, 1], divisions: [2, 2, 1], element: hex8}
  - name: upper
    box: {min: [0.5, 0.5, 1], max: [1.5, 1.5, 2], divisions: [1, 1, 1], element: hex8}
  - name: cap
    box: {min: [0.5, 0.5, 2], max: [1.5, 1.5, 2.5], divisions: [2, 2, 1], element: hex8}
materials:
  soft: {model: linear_elastic, E: 1, nu: 0.0}
  stiff: {model: linear_elastic, E: 3, nu: 0.0}
bodies:
  lower: {blocks: [lower.box], material: stiff}
  upper: {blocks: [upper.box], material: soft}
  cap: {blocks: [cap.box], material: soft}
boundary_conditions:
  - {set: lower.zmin, components: [x, y, z], value: 0}
  - {set: cap.zmax, components: [z], value: -0.01}
interfaces:
  - {name: contact, type: contact, slave: upper.zmin, master: lower.zmax, formulation: mortar}
  - {name: tie, type: tying, slave: upper.zmax, master: cap.zmin, multiplier: dual}
steps: {end_time: 1.0, n_steps: 1}
)";

struct Model {
  input::ProblemConfig config = input::parse_problem(yaml, "interface_specs_test.yaml");
  mesh::Mesh mesh = build_mesh(config);
  SolidModel solid{mesh, describe_model(config, mesh)};
};

TEST(InterfaceSpecs, ContactSpecHasTheSidesAndTheContactModulus) {
  const Model m;
  const InterfaceContext context = interface_context(m.config, m.mesh, m.solid);
  const contact::ContactSpec spec = contact_spec(m.config.interfaces[0], m.mesh, context);
  EXPECT_EQ(spec.name, "contact");
  ASSERT_EQ(spec.slave.size(), 1u);
  ASSERT_EQ(spec.master.size(), 1u);
  EXPECT_EQ(spec.slave[0]->name, "upper.zmin");
  EXPECT_EQ(spec.master[0]->name, "lower.zmax");
  EXPECT_NEAR(spec.reference_modulus, 0.75, 1e-15);
}

TEST(InterfaceSpecs, PrescribedMaskHasTheSupportedComponents) {
  const Model m;
  const InterfaceContext context = interface_context(m.config, m.mesh, m.solid);
  const mesh::SideSet* bottom = m.mesh.find_side_set("lower.zmin");
  const mesh::SideSet* top = m.mesh.find_side_set("cap.zmax");
  ASSERT_TRUE(bottom && top);
  for (Index node : tying::surface_nodes(m.mesh, std::vector<const mesh::SideSet*>{bottom}))
    EXPECT_EQ(context.prescribed_mask[node], 7);
  for (Index node : tying::surface_nodes(m.mesh, std::vector<const mesh::SideSet*>{top}))
    EXPECT_EQ(context.prescribed_mask[node], 4);
  ASSERT_EQ(context.touched.size(), 2u);
}

TEST(InterfaceSpecs, ATiesConstrainedNodesAreTheSupportsAndTheOtherInterfaces) {
  const Model m;
  const InterfaceContext context = interface_context(m.config, m.mesh, m.solid);
  const std::vector<Index> constrained = constrained_nodes(context, 1);
  EXPECT_TRUE(std::is_sorted(constrained.begin(), constrained.end()));
  const auto has = [&](Index n) {
    return std::binary_search(constrained.begin(), constrained.end(), n);
  };
  for (Index n : context.touched[0]) EXPECT_TRUE(has(n)) << "contact node " << n;
  for (Index n : context.dirichlet_nodes) EXPECT_TRUE(has(n)) << "supported node " << n;
  // The tie's own nodes that no support or other interface holds are free.
  Index own_free = 0;
  for (Index n : context.touched[1]) {
    const bool elsewhere = std::find(context.touched[0].begin(), context.touched[0].end(), n) !=
                               context.touched[0].end() ||
                           std::find(context.dirichlet_nodes.begin(), context.dirichlet_nodes.end(),
                                     n) != context.dirichlet_nodes.end();
    EXPECT_EQ(has(n), elsewhere) << "tie node " << n;
    own_free += !elsewhere;
  }
  EXPECT_GT(own_free, 0);
  const tying::TyingSpec spec = tying_spec(m.config.interfaces[1], m.mesh);
  EXPECT_EQ(spec.name, "tie");
  EXPECT_TRUE(spec.condense);
}

TEST(InterfaceSpecs, AnUnknownSideSetNamesTheKey) {
  Model m;
  m.config.interfaces[0].master[0].name = "lower.nowhere";
  try {
    (void)interface_context(m.config, m.mesh, m.solid);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("lower.nowhere"), std::string::npos) << what;
    EXPECT_NE(what.find("interfaces"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace mortise::problem
