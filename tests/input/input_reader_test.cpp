#include "mortise/input/input_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace mortise::input {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

/// "file:line:column" (1-based) of the offset-th character of the first occurrence of needle in
/// text: computed from the text itself, independently of the reader.
std::string location_of(const std::string& text, const std::string& needle, std::size_t offset = 0,
                        const std::string& file = "case.yaml") {
  const std::size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << "'" << needle << "' is not in the test input";
  const std::size_t pos = at + offset;
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < pos && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

/// The message of the InputError parsing text throws ("no error" if none).
std::string error_of(const std::string& text, const std::string& source = "case.yaml") {
  try {
    parse_problem(text, source);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// A small valid problem; tests below edit one thing in it at a time.
const std::string minimal = R"(mesh:
  box: {min: [0, 0, 0], max: [1, 1, 1], divisions: [2, 2, 2]}
materials:
  steel: {model: neo_hooke, E: 1000, nu: 0.3}
bodies:
  cube: {blocks: [box], material: steel}
)";

std::string with(const std::string& extra) {
  return minimal + extra;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

/// A fresh directory for files of one test.
fs::path scratch_directory(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("mortise_input_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void touch(const fs::path& file) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
}

// ---------------------------------------------------------------------------------------------
// A complete input

const std::string complete = R"(title: "Cantilever under a tip load"
mesh:
  - name: beam
    box: {min: [0, 0, 0], max: [10, 1, 1], divisions: [20, 2, 2], element: hex20}
    transforms: [{rotate: {axis: [0, 0, 2], angle: 30, point: [1, 2, 3]}}, {translate: [1, 0, 0]},
                 {scale: 2}]
  - name: other
    file: meshes/other.msh
  - name: blob
    file: blob.geo
    order: 2
    size: 0.25
materials:
  steel: {model: neo_hooke, E: 210000, nu: 0.3}
  rubber: {model: saint_venant_kirchhoff, E: 10, nu: -0.2}
bodies:
  beam: {blocks: [beam.box], material: steel}
  rest: {blocks: [other.volume, blob.inner], material: rubber}
boundary_conditions:
  - {set: beam.xmin, components: [x, y, z], value: 0}
  - {set: beam.xmax, components: [z], value: {table: [[0, 0], [1, -0.5]]}}
  - {set: beam.xmax, components: [y], value: {expression: "0.01*t*x"}}
  - {set: other.bottom, components: [x], value: 2.5, ramp: false}
loads:
  - {type: pressure, side_set: beam.zmax, value: 1.0, follower: false}
  - {type: traction, side_set: beam.xmax, vector: [0, 0, -1]}
  - {type: body_force, body: beam, vector: [0, {expression: "-9.81e-6*t"}, 0], ramp: false}
steps: {end_time: 2.0, n_steps: 4, max_cutbacks: 3}
solver:
  newton: {max_iterations: 30, residual_abs: 1e-9, residual_rel: 1e-8, increment_abs: 1e-11,
           increment_rel: 1e-7}
  linear: umfpack
  threads: 2
output: {directory: out/run1, vtu: false, exodus: true, every: 5}
checks:
  - {name: sigma_zz, quantity: stress, component: zz, body: beam, at: quadrature_points,
     expect: 1000, rel_tol: 1e-10}
  - {quantity: stress, component: xy, block: beam.box, reduction: max_abs, expect: 0, abs_tol: 1e-7}
  - {quantity: displacement, component: z, set: beam.zmax, expect: 0.3343, rel_tol: 1e-10}
  - {quantity: reaction, component: z, set: beam.zmin, expect: -9000, rel_tol: 1e-8}
  - {name: nodal, quantity: stress, component: von_mises, body: beam, at: nodes, expect: 1000,
     rel_tol: 1e-6}
  - {name: balance, quantity: equilibrium, expect: 0, abs_tol: 1e-10}
)";

TEST(InputReader, CompleteInputRoundTripsIntoTheExpectedValues) {
  const fs::path dir = scratch_directory("complete");
  touch(dir / "meshes" / "other.msh");
  touch(dir / "blob.geo");
  const fs::path input = dir / "case.yaml";
  std::ofstream(input) << complete;
  const ProblemConfig c = read_problem(input);

  EXPECT_EQ(c.source, input);
  EXPECT_EQ(c.title, "Cantilever under a tip load");

  ASSERT_EQ(c.mesh.size(), 3u);
  EXPECT_EQ(c.mesh[0].name, "beam");
  EXPECT_EQ(c.mesh[0].where.line, 3);
  const auto& box = std::get<BoxMesh>(c.mesh[0].source);
  EXPECT_EQ(box.min, Vec3(0, 0, 0));
  EXPECT_EQ(box.max, Vec3(10, 1, 1));
  EXPECT_EQ(box.divisions, (std::array<Index, 3>{20, 2, 2}));
  EXPECT_EQ(box.element, fem::CellType::hex20);
  ASSERT_EQ(c.mesh[0].transforms.size(), 3u);
  const auto& rotate = std::get<Rotate>(c.mesh[0].transforms[0]);
  EXPECT_EQ(rotate.axis, Vec3(0, 0, 1));  // normalized
  EXPECT_EQ(rotate.angle_degrees, 30.0);
  EXPECT_EQ(rotate.point, Vec3(1, 2, 3));
  EXPECT_EQ(std::get<Translate>(c.mesh[0].transforms[1]).offset, Vec3(1, 0, 0));
  EXPECT_EQ(std::get<Scale>(c.mesh[0].transforms[2]).factors, Vec3(2, 2, 2));
  const auto& other = std::get<MeshFile>(c.mesh[1].source);
  EXPECT_EQ(other.path, fs::absolute(dir / "meshes" / "other.msh").lexically_normal());
  EXPECT_EQ(other.format, MeshFileFormat::gmsh_msh);
  const auto& blob = std::get<MeshFile>(c.mesh[2].source);
  EXPECT_EQ(blob.format, MeshFileFormat::gmsh_geo);
  EXPECT_EQ(blob.order, 2);
  EXPECT_EQ(blob.size, 0.25);
  EXPECT_EQ(qualified_name(c.mesh[1], "bottom"), "other.bottom");

  ASSERT_EQ(c.materials.size(), 2u);
  EXPECT_EQ(c.materials[0].name, "steel");
  EXPECT_EQ(c.materials[0].material.name(), "neo_hooke");
  EXPECT_EQ(c.materials[0].material.parameter("E"), 210000.0);
  EXPECT_EQ(c.materials[0].material.parameter("nu"), 0.3);
  EXPECT_EQ(c.materials[1].material.name(), "saint_venant_kirchhoff");
  EXPECT_EQ(c.materials[1].material.parameter("nu"), -0.2);

  ASSERT_EQ(c.bodies.size(), 2u);
  EXPECT_EQ(c.bodies[0].name, "beam");
  ASSERT_EQ(c.bodies[1].blocks.size(), 2u);
  EXPECT_EQ(c.bodies[1].blocks[1].name, "blob.inner");
  EXPECT_EQ(c.bodies[1].blocks[1].key_path, "bodies.rest.blocks[1]");
  EXPECT_EQ(c.bodies[1].blocks[1].where.to_string(),
            location_of(complete, "blob.inner]", 0, input.string()));
  EXPECT_EQ(c.bodies[1].material_index, 1u);
  EXPECT_EQ(&c.material_of(c.bodies[0]), &c.materials[0].material);

  ASSERT_EQ(c.boundary_conditions.size(), 4u);
  const auto& fixed = c.boundary_conditions[0];
  EXPECT_EQ(fixed.set.name, "beam.xmin");
  EXPECT_EQ(fixed.components, (std::array<bool, 3>{true, true, true}));
  EXPECT_TRUE(fixed.value.function.is_constant());
  EXPECT_TRUE(fixed.value.scaled_by_load_factor);
  const auto& tabled = c.boundary_conditions[1];
  EXPECT_EQ(tabled.components, (std::array<bool, 3>{false, false, true}));
  EXPECT_EQ(tabled.value.function, ScalarFunction::table({0, 1}, {0, -0.5}));
  EXPECT_FALSE(tabled.value.scaled_by_load_factor);
  const auto& expression = c.boundary_conditions[2].value;
  EXPECT_EQ(expression.function.expression_text(), "0.01*t*x");
  EXPECT_NEAR(expression.evaluate(Vec3(3, 0, 0), 0.5, 0.25), 0.01 * 0.5 * 3, 1e-16);
  const auto& unramped = c.boundary_conditions[3].value;
  EXPECT_FALSE(unramped.scaled_by_load_factor);
  EXPECT_EQ(unramped.evaluate(Vec3::Zero(), 0.5, 0.25), 2.5);
  EXPECT_EQ(fixed.value.evaluate(Vec3::Zero(), 0.5, 0.25), 0.0);
  EXPECT_EQ(c.boundary_conditions[2].set.where.line, 22);

  ASSERT_EQ(c.loads.size(), 3u);
  const auto& pressure = std::get<PressureLoad>(c.loads[0].kind);
  EXPECT_EQ(pressure.side_set.name, "beam.zmax");
  EXPECT_FALSE(pressure.follower);
  EXPECT_EQ(pressure.value.evaluate(Vec3::Zero(), 1.0, 0.5), 0.5);  // 1.0 ramped by 0.5
  const auto& traction = std::get<TractionLoad>(c.loads[1].kind);
  EXPECT_EQ(traction.vector[2].function.constant_value(), -1.0);
  EXPECT_TRUE(traction.vector[2].scaled_by_load_factor);
  const auto& gravity = std::get<BodyForceLoad>(c.loads[2].kind);
  EXPECT_EQ(gravity.body_index, 0u);
  EXPECT_FALSE(gravity.vector[0].scaled_by_load_factor);
  EXPECT_NEAR(gravity.vector[1].evaluate(Vec3::Zero(), 2.0, 1.0), -9.81e-6 * 2.0, 1e-20);

  ASSERT_EQ(c.steps.times.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(c.steps.times[i], 0.5 * (i + 1), 1e-15);
  EXPECT_EQ(c.steps.end_time(), 2.0);
  EXPECT_EQ(c.steps.load_factor(0.5), 0.25);
  EXPECT_EQ(c.steps.max_cutbacks, 3);

  EXPECT_EQ(c.solver.newton.max_iterations, 30);
  EXPECT_EQ(c.solver.newton.residual_abs, 1e-9);
  EXPECT_EQ(c.solver.newton.residual_rel, 1e-8);
  EXPECT_EQ(c.solver.newton.increment_abs, 1e-11);
  EXPECT_EQ(c.solver.newton.increment_rel, 1e-7);
  EXPECT_EQ(c.solver.linear.kind, solver::LinearSolverKind::umfpack);
  EXPECT_EQ(c.solver.threads, 2);

  EXPECT_EQ(c.output.directory, fs::absolute(dir / "out" / "run1").lexically_normal());
  EXPECT_FALSE(c.output.vtu);
  EXPECT_TRUE(c.output.exodus);
  EXPECT_EQ(c.output.every, 5);

  ASSERT_EQ(c.checks.size(), 6u);
  EXPECT_EQ(c.checks[0].name, "sigma_zz");
  EXPECT_EQ(c.checks[0].quantity, CheckQuantity::stress);
  EXPECT_EQ(c.checks[0].component, CheckComponent::zz);
  EXPECT_EQ(c.checks[0].target_kind, CheckTargetKind::body);
  EXPECT_EQ(c.checks[0].at, CheckLocation::quadrature_points);
  EXPECT_EQ(c.checks[0].reduction, CheckReduction::all);
  EXPECT_EQ(c.checks[0].expect, 1000.0);
  EXPECT_EQ(c.checks[0].rel_tol, 1e-10);
  EXPECT_EQ(c.checks[1].name, "checks[1]");
  EXPECT_EQ(c.checks[1].target_kind, CheckTargetKind::block);
  EXPECT_EQ(c.checks[1].target.name, "beam.box");
  EXPECT_EQ(c.checks[1].reduction, CheckReduction::max_abs);
  EXPECT_EQ(c.checks[1].abs_tol, 1e-7);
  EXPECT_EQ(c.checks[2].at, CheckLocation::nodes);
  EXPECT_EQ(c.checks[3].quantity, CheckQuantity::reaction);
  EXPECT_EQ(c.checks[3].target_kind, CheckTargetKind::set);
  EXPECT_EQ(c.checks[4].at, CheckLocation::nodes);  // the output's nodal stress
  EXPECT_EQ(c.checks[5].quantity, CheckQuantity::equilibrium);
  EXPECT_EQ(c.checks[5].target_kind, CheckTargetKind::model);
}

TEST(InputReader, TheExampleInTheDocumentationIsValid) {
  std::ifstream doc(fs::path(MORTISE_SOURCE_DIR) / "docs" / "input.md");
  ASSERT_TRUE(doc) << "docs/input.md not found";
  const std::string text((std::istreambuf_iterator<char>(doc)), std::istreambuf_iterator<char>());
  const std::size_t start = text.find("```yaml\n");
  ASSERT_NE(start, std::string::npos);
  const std::size_t end = text.find("```", start + 8);
  const std::string example = text.substr(start + 8, end - start - 8);
  const fs::path dir = scratch_directory("doc_example");
  touch(dir / "meshes" / "other.msh");
  touch(dir / "ball.geo");
  const ProblemConfig c = parse_problem(example, (dir / "case.yaml").string());
  EXPECT_EQ(c.mesh.size(), 3u);
  EXPECT_EQ(c.materials.size(), 2u);
  EXPECT_EQ(c.bodies.size(), 2u);
  EXPECT_EQ(c.boundary_conditions.size(), 4u);
  EXPECT_EQ(c.loads.size(), 3u);
  EXPECT_EQ(c.steps.times.size(), 10u);
  EXPECT_EQ(c.checks.size(), 4u);
}

TEST(InputReader, DefaultsOfAMinimalInput) {
  const ProblemConfig c = parse_problem(minimal, "case.yaml");
  ASSERT_EQ(c.mesh.size(), 1u);
  EXPECT_EQ(c.mesh[0].name, "");
  EXPECT_EQ(qualified_name(c.mesh[0], "xmin"), "xmin");
  EXPECT_EQ(std::get<BoxMesh>(c.mesh[0].source).element, fem::CellType::hex8);
  EXPECT_TRUE(c.boundary_conditions.empty());
  EXPECT_TRUE(c.loads.empty());
  EXPECT_EQ(c.steps.times, std::vector<double>{1.0});
  EXPECT_EQ(c.steps.max_cutbacks, 5);
  const SolverConfig defaults;
  EXPECT_EQ(c.solver.newton.max_iterations, defaults.newton.max_iterations);
  EXPECT_EQ(c.solver.linear.kind, solver::LinearSolverKind::automatic);
  EXPECT_EQ(c.output.directory, fs::absolute("results").lexically_normal());
  EXPECT_TRUE(c.output.vtu);
}

TEST(InputReader, StepTimesGivenExplicitly) {
  const ProblemConfig c = parse_problem(with("steps: {times: [0.1, 0.3, 1.0]}\n"), "case.yaml");
  EXPECT_EQ(c.steps.times, (std::vector<double>{0.1, 0.3, 1.0}));
  EXPECT_EQ(c.steps.end_time(), 1.0);
}

TEST(InputReader, LinearSolverAsANameOrAMapping) {
  const ProblemConfig named = parse_problem(with("solver: {linear: umfpack}\n"), "case.yaml");
  EXPECT_EQ(named.solver.linear.kind, solver::LinearSolverKind::umfpack);
  if (!solver::petsc_available()) return;  // the PETSc solvers: an error, tested below
  const ProblemConfig mapped =
      parse_problem(with("solver:\n  linear: {type: gamg, rtol: 1e-9, max_iterations: 300,\n"
                         "           petsc_options: \"-ksp_monitor -pc_gamg_threshold 0.02\"}\n"),
                    "case.yaml");
  EXPECT_EQ(mapped.solver.linear.kind, solver::LinearSolverKind::gamg);
  EXPECT_EQ(mapped.solver.linear.rtol, 1e-9);
  EXPECT_EQ(mapped.solver.linear.max_iterations, 300);
  EXPECT_EQ(mapped.solver.linear.petsc_options, "-ksp_monitor -pc_gamg_threshold 0.02");
  const ProblemConfig defaults = parse_problem(with("solver: {linear: {type: hypre}}\n"), "c.yaml");
  EXPECT_EQ(defaults.solver.linear.kind, solver::LinearSolverKind::hypre);
  EXPECT_EQ(defaults.solver.linear.rtol, solver::LinearSolverSettings{}.rtol);
}

TEST(InputReader, StepsPredictor) {
  EXPECT_FALSE(parse_problem(with(""), "c.yaml").steps.extrapolate);
  EXPECT_TRUE(
      parse_problem(with("steps: {end_time: 1, n_steps: 2, predictor: extrapolate}\n"), "c.yaml")
          .steps.extrapolate);
  EXPECT_FALSE(parse_problem(with("steps: {end_time: 1, n_steps: 2, predictor: none}\n"), "c.yaml")
                   .steps.extrapolate);
}

TEST(InputReader, ContactSolveChoosesThePreconditionedOrTheDirectSolve) {
  EXPECT_TRUE(parse_problem(with(""), "c.yaml").solver.newton.structured_solve);
  EXPECT_TRUE(parse_problem(with("solver: {contact_solve: auto}\n"), "c.yaml")
                  .solver.newton.structured_solve);
  EXPECT_FALSE(parse_problem(with("solver: {contact_solve: direct}\n"), "c.yaml")
                   .solver.newton.structured_solve);
}

// ---------------------------------------------------------------------------------------------
// Bad inputs: each names file:line:column and the key path

TEST(InputReaderErrors, BadPredictorNamesTheKeyAndTheChoices) {
  const std::string bad = with("steps: {end_time: 1, n_steps: 2, predictor: linear}\n");
  EXPECT_THAT(error_of(bad), HasSubstr(location_of(bad, "linear") + ": 'steps.predictor': "
                                                                    "predictor must be 'none'"));
}

TEST(InputReaderErrors, TheNewCheckQuantitiesNameWhatIsWrong) {
  // equilibrium belongs to the whole model: no target, no reduction.
  EXPECT_THAT(error_of(with("checks:\n  - {quantity: equilibrium, body: cube, expect: 0, abs_tol: "
                            "1}\n")),
              HasSubstr("equilibrium is a quantity of the whole model"));
  EXPECT_THAT(error_of(with("checks:\n  - {quantity: equilibrium, reduction: max, expect: 0, "
                            "abs_tol: 1}\n")),
              HasSubstr("equilibrium is already one value"));
  // Displacement is nodal; stress may be checked at either.
  EXPECT_THAT(error_of(with("checks:\n  - {quantity: displacement, component: x, body: cube, at: "
                            "quadrature_points, expect: 0, abs_tol: 1}\n")),
              HasSubstr("displacement is checked at nodes"));
  EXPECT_EQ(error_of(with("checks:\n  - {quantity: stress, component: xx, body: cube, at: nodes, "
                          "expect: 0, abs_tol: 1}\n")),
            "no error");
  // Contact quantities need a contact interface.
  EXPECT_THAT(error_of(with("checks:\n  - {quantity: penetration, body: cube, expect: 0, abs_tol: "
                            "1}\n")),
              HasSubstr("a penetration check needs 'interface: <name>'"));
  EXPECT_THAT(error_of(with("checks:\n  - {quantity: line_traction, component: normal, body: "
                            "cube, reduction: spread, expect: 0, abs_tol: 1}\n")),
              HasSubstr("a line_traction check needs 'interface: <name>'"));
}

TEST(InputReaderErrors, BadContactSolveNamesTheKeyAndTheChoices) {
  const std::string bad = with("solver: {contact_solve: lu}\n");
  EXPECT_THAT(error_of(bad), HasSubstr(location_of(bad, "lu") + ": 'solver.contact_solve': "
                                                                "contact_solve must be 'auto'"));
  EXPECT_THAT(error_of(bad), HasSubstr("got 'lu'"));
}

TEST(InputReaderErrors, BadLinearSolverSettingsNameTheKey) {
  const std::string direct_rtol = with("solver: {linear: {type: umfpack, rtol: 1e-6}}\n");
  EXPECT_THAT(error_of(direct_rtol),
              HasSubstr(location_of(direct_rtol, "1e-6") +
                        ": 'solver.linear.rtol': 'rtol' applies to the iterative solvers (gamg, "
                        "hypre) only, not to 'umfpack'"));
  const std::string options = with("solver: {linear: {type: cholmod, petsc_options: -a}}\n");
  EXPECT_THAT(error_of(options), HasSubstr("'petsc_options' applies to the PETSc solvers"));
  const std::string no_type = with("solver: {linear: {rtol: 1e-6}}\n");
  EXPECT_THAT(error_of(no_type),
              HasSubstr("missing required key 'type' in linear solver settings"));
  if (solver::petsc_available()) {
    const std::string rtol = with("solver: {linear: {type: gamg, rtol: 2}}\n");
    EXPECT_THAT(error_of(rtol),
                HasSubstr(location_of(rtol, "2}") +
                          ": 'solver.linear.rtol': rtol must lie in (0, 1), got 2"));
    const std::string its = with("solver: {linear: {type: hypre, max_iterations: 0}}\n");
    EXPECT_THAT(error_of(its), HasSubstr("max_iterations must be at least 1, got 0"));
  } else {
    const std::string gamg = with("solver: {linear: gamg}\n");
    EXPECT_THAT(error_of(gamg), HasSubstr(location_of(gamg, "gamg") +
                                          ": 'solver.linear': linear solver 'gamg' needs PETSc, "
                                          "and this build of Mortise has none"));
  }
}

TEST(InputReaderErrors, MalformedYamlReportsTheParserPosition) {
  const std::string text = "mesh: 1\nmaterials: a: b\n";
  // The second ':' on line 2 is illegal.
  EXPECT_THAT(error_of(text), HasSubstr(location_of(text, "a: b", 1) + ": malformed YAML"));
  const std::string flow = "mesh: [1, 2]]\n";
  EXPECT_THAT(error_of(flow), HasSubstr(location_of(flow, "]]", 1) + ": malformed YAML"));
  EXPECT_THAT(error_of(""), HasSubstr("case.yaml: the input is empty"));
}

TEST(InputReaderErrors, UnknownKeysAtSeveralDepthsSuggestTheClosest) {
  const std::string top = with("materails: {}\n");
  EXPECT_THAT(error_of(top), HasSubstr(location_of(top, "materails") +
                                       ": 'materails': unknown key 'materails' in the problem "
                                       "description; did you mean 'materials'?"));
  const std::string box = replaced(minimal, "divisions", "divsions");
  EXPECT_THAT(error_of(box), HasSubstr(location_of(box, "divsions") + ": 'mesh.box.divsions'"));
  EXPECT_THAT(error_of(box), HasSubstr("did you mean 'divisions'?"));
  const std::string material = replaced(minimal, "nu: 0.3", "Nu: 0.3");
  EXPECT_THAT(error_of(material), HasSubstr(location_of(material, "Nu") +
                                            ": 'materials.steel.Nu': unknown key 'Nu' in a "
                                            "neo_hooke material; did you mean 'nu'?"));
  const std::string newton = with("solver:\n  newton: {max_iteration: 3}\n");
  EXPECT_THAT(error_of(newton),
              HasSubstr(location_of(newton, "max_iteration") + ": 'solver.newton.max_iteration'"));
  EXPECT_THAT(error_of(newton), HasSubstr("did you mean 'max_iterations'?"));
  const std::string bc = with(
      "boundary_conditions:\n"
      "  - {set: xmin, components: [x], value: 0}\n"
      "  - {set: xmin, component: [y], value: 0}\n");
  EXPECT_THAT(error_of(bc),
              HasSubstr(location_of(bc, "component:") + ": 'boundary_conditions[1].component'"));
  EXPECT_THAT(error_of(bc), HasSubstr("did you mean 'components'?"));
  // Nothing close: the valid keys are listed instead.
  const std::string far = with("output: {zzzzzz: 1}\n");
  EXPECT_THAT(error_of(far),
              HasSubstr("expected one of: directory, vtu, exodus, every, fields, stress_recovery"));
}

TEST(InputReaderErrors, OutputFieldsAndRecovery) {
  EXPECT_THAT(error_of(with("output: {stress_recovery: l2}\n")),
              HasSubstr("unknown stress recovery 'l2'"));
  EXPECT_THAT(error_of(with("output: {fields: displacement}\n")),
              HasSubstr("'fields' must be a list of field names"));
  EXPECT_THAT(error_of(with("output: {fields: [strain, strain]}\n")),
              HasSubstr("field 'strain' is listed twice"));
  const ProblemConfig c = parse_problem(
      with("output: {fields: [strain], stress_recovery: cell_average}\n"), "case.yaml");
  ASSERT_EQ(c.output.fields.size(), 1u);
  EXPECT_EQ(c.output.fields[0].name, "strain");
  EXPECT_EQ(c.output.fields[0].key_path, "output.fields[0]");
  EXPECT_EQ(c.output.stress_recovery, fem::NodalRecovery::cell_average);
}

TEST(InputReaderErrors, WrongTypes) {
  const std::string e = replaced(minimal, "E: 1000", "E: stiff");
  EXPECT_THAT(error_of(e), HasSubstr(location_of(e, "stiff") +
                                     ": 'materials.steel.E': expected a number, got 'stiff'"));
  const std::string divisions = replaced(minimal, "divisions: [2, 2, 2]", "divisions: 2");
  EXPECT_THAT(error_of(divisions),
              HasSubstr(location_of(divisions, "divisions: 2", 11) + ": 'mesh.box.divisions'"));
  const std::string fractional =
      replaced(minimal, "divisions: [2, 2, 2]", "divisions: [2, 2.5, 2]");
  EXPECT_THAT(error_of(fractional), HasSubstr(location_of(fractional, "2.5") +
                                              ": 'mesh.box.divisions[1]': expected an integer"));
  const std::string bc = with("boundary_conditions:\n  - {set: xmin, components: x, value: 0}\n");
  EXPECT_THAT(error_of(bc), HasSubstr(location_of(bc, "x, value", 0) +
                                      ": 'boundary_conditions[0].components': expected a "
                                      "non-empty list"));
  const std::string value =
      with("boundary_conditions:\n  - {set: xmin, components: [x], value: abc}\n");
  EXPECT_THAT(error_of(value), HasSubstr(location_of(value, "abc") +
                                         ": 'boundary_conditions[0].value': expected a number, "
                                         "{table: [[t, value], ...]} or {expression: \"...\"}"));
  const std::string follower =
      with("loads:\n  - {type: pressure, side_set: zmax, value: 1, follower: maybe}\n");
  EXPECT_THAT(error_of(follower), HasSubstr(location_of(follower, "maybe") +
                                            ": 'loads[0].follower': expected true or false"));
}

TEST(InputReaderErrors, MissingRequiredKeys) {
  const std::string e = replaced(minimal, "E: 1000, ", "");
  EXPECT_THAT(error_of(e), HasSubstr(location_of(e, "{model") +
                                     ": 'materials.steel.E': missing required key 'E'"));
  const std::string no_bodies = minimal.substr(0, minimal.find("bodies:"));
  EXPECT_THAT(error_of(no_bodies),
              HasSubstr("case.yaml:1:1: 'bodies': missing required key 'bodies'"));
  const std::string load = with("loads:\n  - {side_set: zmax, value: 1}\n");
  EXPECT_THAT(error_of(load), HasSubstr(location_of(load, "{side_set") +
                                        ": 'loads[0].type': missing required key 'type'"));
}

TEST(InputReaderErrors, BadEnumValuesSuggestTheClosest) {
  const std::string model = replaced(minimal, "neo_hooke", "neo_hook");
  EXPECT_THAT(error_of(model), HasSubstr(location_of(model, "neo_hook") +
                                         ": 'materials.steel.model': unknown material model "
                                         "'neo_hook'; did you mean 'neo_hooke'?"));
  const std::string element = replaced(minimal, "divisions: [2, 2, 2]", "element: hex21");
  EXPECT_THAT(error_of(element), HasSubstr(location_of(element, "hex21") +
                                           ": 'mesh.box.element': unknown volume element type "
                                           "'hex21'; did you mean 'hex20'?"));
  const std::string surface = replaced(minimal, "divisions: [2, 2, 2]", "element: quad4");
  EXPECT_THAT(error_of(surface), HasSubstr("unknown volume element type 'quad4'"));
  const std::string linear = with("solver: {linear: cholmd}\n");
  EXPECT_THAT(error_of(linear),
              HasSubstr(location_of(linear, "cholmd") + ": 'solver.linear': unknown linear solver "
                                                        "'cholmd'; did you mean 'cholmod'?"));
  const std::string load = with("loads:\n  - {type: presure, side_set: zmax, value: 1}\n");
  EXPECT_THAT(error_of(load), HasSubstr(location_of(load, "presure") +
                                        ": 'loads[0].type': unknown load type 'presure'; did you "
                                        "mean 'pressure'?"));
}

TEST(InputReaderErrors, YoungsModulusMustBePositive) {
  for (const std::string bad : {"0", "-5", "-1e-30"}) {
    const std::string text = replaced(minimal, "E: 1000", "E: " + bad);
    EXPECT_THAT(error_of(text), HasSubstr(location_of(text, "E: ", 3) +
                                          ": 'materials.steel.E': Young's modulus E must be "
                                          "positive, got " +
                                          bad))
        << bad;
  }
  EXPECT_EQ(error_of(replaced(minimal, "E: 1000", "E: 1e-30")), "no error");
}

TEST(InputReaderErrors, PoissonsRatioMustLieInTheOpenInterval) {
  for (const std::string bad : {"0.5", "-1", "0.7", "-3"}) {
    const std::string text = replaced(minimal, "nu: 0.3", "nu: " + bad);
    EXPECT_THAT(error_of(text), HasSubstr(location_of(text, "nu: ", 4) +
                                          ": 'materials.steel.nu': Poisson's ratio nu must lie "
                                          "in (-1, 0.5)"))
        << bad;
  }
  for (const std::string good : {"0.4999", "-0.999", "0"})
    EXPECT_EQ(error_of(replaced(minimal, "nu: 0.3", "nu: " + good)), "no error") << good;
}

TEST(InputReaderErrors, EmptyOrRepeatedComponents) {
  const std::string empty =
      with("boundary_conditions:\n  - {set: xmin, components: [], value: 0}\n");
  EXPECT_THAT(error_of(empty), HasSubstr(location_of(empty, "[]") +
                                         ": 'boundary_conditions[0].components': expected a "
                                         "non-empty list of x, y, z"));
  const std::string twice =
      with("boundary_conditions:\n  - {set: xmin, components: [x, y, x], value: 0}\n");
  EXPECT_THAT(error_of(twice), HasSubstr(location_of(twice, "x, y, x]", 6) +
                                         ": 'boundary_conditions[0].components[2]': component 'x' "
                                         "is given twice"));
  const std::string unknown =
      with("boundary_conditions:\n  - {set: xmin, components: [w], value: 0}\n");
  EXPECT_THAT(error_of(unknown), HasSubstr("'boundary_conditions[0].components[0]': unknown "
                                           "component 'w'"));
}

TEST(InputReaderErrors, TableMustIncreaseInTime) {
  const std::string text = with(
      "boundary_conditions:\n"
      "  - {set: xmin, components: [x], value: 0}\n"
      "  - {set: xmin, components: [z], value: {table: [[0, 0], [1, 2], [1, 3]]}}\n");
  EXPECT_THAT(error_of(text), HasSubstr(location_of(text, "[1, 3]") +
                                        ": 'boundary_conditions[1].value.table[2]': table times "
                                        "must be strictly increasing"));
  const std::string row =
      with("boundary_conditions:\n  - {set: xmin, components: [z], value: {table: [[0, 0, 1]]}}\n");
  EXPECT_THAT(error_of(row), HasSubstr("'boundary_conditions[0].value.table[0]': expected a row "
                                       "[t, value]"));
}

TEST(InputReaderErrors, BadExpressionReportsTheParserMessageAtTheKey) {
  const std::string text = with(
      "boundary_conditions:\n"
      "  - {set: xmin, components: [y],\n"
      "     value: {expression: \"0.01*t*\"}}\n");
  const std::string message = error_of(text);
  EXPECT_THAT(message, HasSubstr(location_of(text, "\"0.01*t*\"") +
                                 ": 'boundary_conditions[0].value.expression': bad expression "
                                 "'0.01*t*'"));
  const std::string variable =
      with("loads:\n  - {type: pressure, side_set: zmax, value: {expression: \"2*q\"}}\n");
  EXPECT_THAT(error_of(variable), HasSubstr(location_of(variable, "\"2*q\"") +
                                            ": 'loads[0].value.expression': bad expression"));
}

TEST(InputReaderErrors, MissingMeshFileIsNamedWithItsResolvedPath) {
  const fs::path dir = scratch_directory("missing");
  const std::string text =
      replaced(minimal, "box: {min: [0, 0, 0], max: [1, 1, 1], divisions: [2, 2, 2]}",
               "file: parts/../parts/gone.msh");
  const std::string source = (dir / "case.yaml").string();
  const std::string message = error_of(text, source);
  EXPECT_THAT(message,
              HasSubstr(location_of(text, "parts/", 0, source) + ": 'mesh.file': mesh file '" +
                        (fs::absolute(dir) / "parts" / "gone.msh").string() + "' does not exist"));
  // Present next to the input file: accepted, whatever the working directory.
  touch(dir / "parts" / "gone.msh");
  EXPECT_EQ(error_of(text, source), "no error");
}

TEST(InputReaderErrors, NegativeOrZeroDivisions) {
  const std::string text = replaced(minimal, "divisions: [2, 2, 2]", "divisions: [2, -3, 2]");
  EXPECT_THAT(error_of(text), HasSubstr(location_of(text, "-3") +
                                        ": 'mesh.box.divisions[1]': divisions must be positive "
                                        "integers, got -3"));
  EXPECT_THAT(error_of(replaced(minimal, "divisions: [2, 2, 2]", "divisions: [0, 2, 2]")),
              HasSubstr("'mesh.box.divisions[0]'"));
  const std::string box = replaced(minimal, "max: [1, 1, 1]", "max: [1, 0, 1]");
  EXPECT_THAT(error_of(box), HasSubstr("'mesh.box.max': max [1, 0, 1] must exceed min"));
}

TEST(InputReaderErrors, DuplicateKeysAndNames) {
  const std::string text = replaced(minimal, "nu: 0.3", "nu: 0.3, E: 2");
  EXPECT_THAT(error_of(text),
              HasSubstr(location_of(text, "E: 2") + ": 'materials.steel.E': duplicate key 'E'"));
  const std::string parts = R"(mesh:
  - {name: a, box: {min: [0, 0, 0], max: [1, 1, 1]}}
  - {name: a, box: {min: [0, 0, 0], max: [1, 1, 1]}}
materials: {steel: {model: neo_hooke, E: 1, nu: 0}}
bodies: {b: {blocks: [a.box], material: steel}}
)";
  EXPECT_THAT(error_of(parts),
              HasSubstr("case.yaml:3:5: 'mesh[1]': mesh part name 'a' is used twice"));
}

TEST(InputReaderErrors, NamesOfConfigItemsAreResolvedAtReadTime) {
  const std::string material = replaced(minimal, "material: steel", "material: steal");
  EXPECT_THAT(error_of(material), HasSubstr(location_of(material, "steal") +
                                            ": 'bodies.cube.material': no material named 'steal'; "
                                            "did you mean 'steel'?"));
  const std::string body = with("loads:\n  - {type: body_force, body: cub, vector: [0, 0, -1]}\n");
  EXPECT_THAT(error_of(body), HasSubstr(location_of(body, "cub,") +
                                        ": 'loads[0].body': no body named 'cub'; did you mean "
                                        "'cube'?"));
  // With named parts, set names need a known part prefix.
  const std::string parts = R"(mesh:
  - {name: beam, box: {min: [0, 0, 0], max: [1, 1, 1]}}
  - {name: plate, box: {min: [0, 0, 0], max: [1, 1, 1]}}
materials: {steel: {model: neo_hooke, E: 1, nu: 0}}
bodies: {b: {blocks: [beam.box, plate.box], material: steel}}
boundary_conditions:
  - {set: bema.xmin, components: [x], value: 0}
)";
  EXPECT_THAT(error_of(parts), HasSubstr(location_of(parts, "bema") +
                                         ": 'boundary_conditions[0].set': 'bema.xmin' names no "
                                         "mesh part"));
  EXPECT_THAT(error_of(parts), HasSubstr("did you mean 'beam'?"));
}

TEST(InputReaderErrors, ChecksAreConsistent) {
  const std::string component =
      with("checks:\n  - {quantity: stress, component: x, body: cube, expect: 0, abs_tol: 1}\n");
  EXPECT_THAT(error_of(component),
              HasSubstr("'checks[0].component': component 'x' does not apply to stress"));
  const std::string tolerance =
      with("checks:\n  - {quantity: displacement, component: x, set: xmax, expect: 0}\n");
  EXPECT_THAT(error_of(tolerance), HasSubstr("give 'rel_tol' or 'abs_tol'"));
  const std::string reduction = with(
      "checks:\n  - {quantity: displacement, component: x, set: xmax, reduction: maximum, expect: "
      "0, rel_tol: 1}\n");
  EXPECT_THAT(error_of(reduction), HasSubstr("'checks[0].reduction': unknown reduction 'maximum'"));
  const std::string reaction =
      with("checks:\n  - {quantity: reaction, component: z, body: cube, expect: 0, rel_tol: 1}\n");
  EXPECT_THAT(error_of(reaction), HasSubstr("'checks[0].body': a reaction is the sum over"));
}

TEST(InputReaderErrors, StepsAreConsistent) {
  EXPECT_THAT(error_of(with("steps: {times: [0.1, 0.3], n_steps: 2}\n")),
              HasSubstr("'steps.n_steps': give either 'times'"));
  EXPECT_THAT(error_of(with("steps: {times: [0.3, 0.1]}\n")),
              HasSubstr("'steps.times[1]': step times must be strictly increasing"));
  EXPECT_THAT(error_of(with("steps: {n_steps: 0}\n")), HasSubstr("'steps.n_steps'"));
  EXPECT_THAT(error_of(with("steps: {end_time: -1}\n")), HasSubstr("'steps.end_time'"));
}

TEST(InputReaderErrors, RampAppliesToNumbersOnly) {
  const std::string text = with(
      "boundary_conditions:\n  - {set: xmin, components: [x], value: {expression: \"t\"}, ramp: "
      "true}\n");
  EXPECT_THAT(error_of(text), HasSubstr(location_of(text, "true") +
                                        ": 'boundary_conditions[0].ramp': 'ramp' applies to "
                                        "plain numbers only"));
}

TEST(InputReaderErrors, UnreadableFile) {
  try {
    read_problem("/nonexistent/mortise/case.yaml");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/mortise/case.yaml: cannot open"));
  }
}

// ---------------------------------------------------------------------------------------------
// References checked against the loaded mesh

mesh::Mesh small_mesh() {
  mesh::Mesh m;
  m.blocks.push_back({"box", 1, fem::CellType::hex8, {}});
  m.node_sets.push_back({"xmin", 1, {0}});
  m.node_sets.push_back({"corner", 2, {0}});
  m.side_sets.push_back({"xmin", 1, {mesh::Side{0, 0, 3}}});
  m.side_sets.push_back({"zmax", 2, {mesh::Side{0, 0, 5}}});
  return m;
}

TEST(ValidateAgainstMesh, AcceptsExistingReferences) {
  const ProblemConfig c = parse_problem(
      with("boundary_conditions:\n  - {set: corner, components: [x], value: 0}\n"
           "loads:\n  - {type: pressure, side_set: zmax, value: 1}\n"
           "checks:\n  - {quantity: stress, component: zz, block: box, expect: 0, abs_tol: 1}\n"),
      "case.yaml");
  EXPECT_NO_THROW(validate_against_mesh(c, small_mesh()));
}

TEST(ValidateAgainstMesh, ReportsTheReferencingKeyWithASuggestion) {
  const std::string bc = with(
      "boundary_conditions:\n  - {set: xmin, components: [x], value: 0}\n"
      "  - {set: zmx, components: [z], value: 0}\n");
  const ProblemConfig c = parse_problem(bc, "case.yaml");
  try {
    validate_against_mesh(c, small_mesh());
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(location_of(bc, "zmx") +
                                    ": 'boundary_conditions[1].set': the mesh has no node set or "
                                    "side set named 'zmx'; did you mean 'zmax'?"));
    EXPECT_EQ(e.key_path(), "boundary_conditions[1].set");
  }

  const std::string block = replaced(minimal, "blocks: [box]", "blocks: [bx]");
  try {
    validate_against_mesh(parse_problem(block, "case.yaml"), small_mesh());
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(location_of(block, "bx]") +
                                    ": 'bodies.cube.blocks[0]': the mesh has no block named 'bx'"));
  }

  const std::string pressure = with("loads:\n  - {type: pressure, side_set: corner, value: 1}\n");
  try {
    validate_against_mesh(parse_problem(pressure, "case.yaml"), small_mesh());
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(location_of(pressure, "corner") +
                                    ": 'loads[0].side_set': 'corner' is a node set"));
  }
}

TEST(Check, PassesWithinTheLargerOfTheTolerances) {
  Check check;
  check.expect = 100.0;
  check.rel_tol = 1e-3;  // 0.1
  check.abs_tol = 1e-6;
  EXPECT_TRUE(check.passes(100.09));
  EXPECT_FALSE(check.passes(100.11));
  check.expect = 0.0;
  EXPECT_TRUE(check.passes(5e-7));
  EXPECT_FALSE(check.passes(2e-6));
  EXPECT_FALSE(check.passes(std::nan("")));
}

}  // namespace
}  // namespace mortise::input
