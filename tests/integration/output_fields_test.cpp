// Derived output fields: principal stresses (largest first) at the nodes of a uniaxial bar,
// sigma_zz = 1000 exactly: principal values (1000, 0, 0); and the interface surface series of a
// contact run carries its fields with one value per slave node.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "mortise/base/error.h"
#include "mortise/input/input_reader.h"
#include "mortise/output/pvd_writer.h"
#include "mortise/problem/run.h"
#include "support/vtu_reader.h"

namespace mortise {
namespace {

const std::filesystem::path source_dir = MORTISE_SOURCE_DIR;

std::filesystem::path run_example(const std::string& dir, const std::string& name) {
  const auto out = std::filesystem::temp_directory_path() /
                   ("mortise_fields_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  problem::RunOptions options;
  options.output_directory = out;
  const auto result =
      problem::run(input::read_problem(source_dir / "examples" / dir / (name + ".yaml")), options);
  EXPECT_EQ(result.exit_code, problem::exit_ok);
  return out;
}

TEST(OutputFields, PrincipalStressesOfAUniaxialBar) {
  const auto out = run_example("uniaxial_tension_svk", "uniaxial_tension_svk");
  const auto frames = output::read_pvd(out / "results.pvd");
  const output::VtuFile vtu = output::read_vtu(out / frames.back().file);
  const output::VtuArray* p = vtu.find_point_array("principal_stress");
  ASSERT_NE(p, nullptr);
  ASSERT_EQ(p->values.size(), 3u * vtu.n_points());
  for (Index n = 0; n < vtu.n_points(); ++n) {
    EXPECT_NEAR(p->values[3 * n], 1000.0, 1e-7) << "node " << n;
    EXPECT_NEAR(p->values[3 * n + 1], 0.0, 1e-7) << "node " << n;
    EXPECT_NEAR(p->values[3 * n + 2], 0.0, 1e-7) << "node " << n;
    EXPECT_GE(p->values[3 * n], p->values[3 * n + 1]);
    EXPECT_GE(p->values[3 * n + 1], p->values[3 * n + 2]);
  }
}

/// The names and values of the one-value FieldData arrays of a .vtu file.
std::map<std::string, int> field_values(const std::filesystem::path& vtu) {
  std::ifstream in(vtu);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::map<std::string, int> out;
  const auto begin = text.find("<FieldData>"), end = text.find("</FieldData>");
  if (begin == std::string::npos) return out;
  for (auto at = text.find("Name=\"", begin); at < end; at = text.find("Name=\"", at + 1)) {
    const auto name_end = text.find('"', at + 6);
    const auto value = text.find('>', name_end) + 1;
    out[text.substr(at + 6, name_end - at - 6)] = std::stoi(text.substr(value));
  }
  return out;
}

// Blocks and bodies carry their names: the cell fields `block` (id) and `body` (1-based) with
// one-value Int32 FieldData arrays "block <id>: <name>" and "body <k>: <name>" holding the number.
TEST(OutputFields, BlocksAndBodiesAreNamed) {
  const auto out = run_example("contact_patch", "contact_patch_tet4");
  const auto frames = output::read_pvd(out / "results.pvd");
  const auto path = out / frames.back().file;
  const std::map<std::string, int> names = field_values(path);
  ASSERT_EQ(names.size(), 4u);
  EXPECT_EQ(names.at("body 1: lower"), 1);
  EXPECT_EQ(names.at("body 2: upper"), 2);
  int blocks = 0;
  for (const auto& [name, id] : names)
    if (name.rfind("block ", 0) == 0) {
      ++blocks;
      EXPECT_TRUE(name == fmt::format("block {}: lower.box", id) ||
                  name == fmt::format("block {}: upper.box", id))
          << name;
    }
  EXPECT_EQ(blocks, 2);
  const output::VtuFile vtu = output::read_vtu(path);
  const output::VtuArray* body = vtu.find_cell_array("body");
  ASSERT_NE(body, nullptr);
  std::set<std::int64_t> bodies(body->int_values.begin(), body->int_values.end());
  EXPECT_EQ(bodies, (std::set<std::int64_t>{1, 2}));
}

TEST(OutputFields, ContactSurfaceSeriesHoldsTheContactFields) {
  const auto out = run_example("contact_patch", "contact_patch_tet4");
  const auto frames = output::read_pvd(out / "interface_contact.pvd");
  ASSERT_GE(frames.size(), 2u);
  const output::VtuFile vtu = output::read_vtu(out / frames.back().file);
  EXPECT_EQ(vtu.n_points(), 64);  // the 8 x 8 slave nodes
  for (const char* name :
       {"displacement", "lagrange_multiplier", "contact_traction", "contact_pressure", "normal",
        "weighted_gap", "normal_gap", "contact_status", "contact_force"})
    EXPECT_NE(vtu.find_point_array(name), nullptr) << name;
  const output::VtuArray* p = vtu.find_point_array("contact_pressure");
  ASSERT_NE(p, nullptr);
  for (double v : p->values) EXPECT_NEAR(v, 1.0, 1e-9);

  // globals.csv: a header, the reference row (step 0, t = 0) and one row per step; at the end
  // the contact carries 25 and the lower block's support takes the whole load, 100 (pressure 1
  // on its 10 x 10 top).
  std::ifstream csv(out / "globals.csv");
  std::vector<std::string> lines;
  for (std::string line; std::getline(csv, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 4u);  // header + t = 0 + 2 steps
  const auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    return cells;
  };
  const auto header = split(lines[0]), first = split(lines[1]), last = split(lines[3]);
  ASSERT_EQ(header.size(), first.size());
  EXPECT_EQ(first[0], "0");
  EXPECT_EQ(std::stod(first[1]), 0.0);
  ASSERT_EQ(header.size(), last.size());
  const auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return it == header.end() ? std::nan("") : std::stod(last[it - header.begin()]);
  };
  EXPECT_NEAR(column("time"), 1.0, 1e-15);
  EXPECT_NEAR(column("contact_contact_slave_force_z"), 25.0, 1e-8);
  EXPECT_NEAR(column("contact_contact_master_force_z"), -25.0, 1e-8);
  EXPECT_NEAR(column("contact_contact_active"), 64.0, 0.0);
  EXPECT_NEAR(column("reaction_lower.zmin_z"), 100.0, 1e-8);
  // Force against displacement without arithmetic: the load factor and the mean displacement of
  // every boundary-condition set (the upper top, held laterally, moves down by 0.007996).
  EXPECT_NEAR(column("load_factor"), 1.0, 1e-15);
  EXPECT_NEAR(column("u_upper.zmax_x"), 0.0, 1e-15);
  EXPECT_NEAR(column("u_upper.zmax_z"), -0.007996000001, 1e-9);
  EXPECT_NEAR(column("load_z"), -100.0, 1e-9);  // 25 on the upper top, 75 on the free lower one
}

/// The uniaxial bar's input with `output` entries replaced (yaml-cpp edit, mesh paths kept).
input::ProblemConfig bar_with_output(const std::string& key, const YAML::Node& value) {
  const auto path = source_dir / "examples/uniaxial_tension_svk/uniaxial_tension_svk.yaml";
  YAML::Node root = YAML::LoadFile(path.string());
  root["output"][key] = value;
  YAML::Emitter emitter;
  emitter << root;
  return input::parse_problem(emitter.c_str(), path.string());
}

// output.fields selects the volume fields; strain is the Green-Lagrange strain of the SVK bar,
// E_zz = (lambda^2 - 1) / 2 with lambda from the example's closed-form solution, E_xx = 0 (nu = 0).
TEST(OutputFields, SelectionAndStrain) {
  YAML::Node fields;
  fields.push_back("displacement");
  fields.push_back("strain");
  fields.push_back("cell_strain");
  input::ProblemConfig config = bar_with_output("fields", fields);
  const auto out = std::filesystem::temp_directory_path() /
                   ("mortise_fields_selection_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  problem::RunOptions options;
  options.output_directory = out;
  ASSERT_EQ(problem::run(config, options).exit_code, problem::exit_ok);
  const auto frames = output::read_pvd(out / "results.pvd");
  const output::VtuFile vtu = output::read_vtu(out / frames.back().file);
  EXPECT_NE(vtu.find_point_array("displacement"), nullptr);
  EXPECT_EQ(vtu.find_point_array("cauchy_stress"), nullptr);
  EXPECT_EQ(vtu.find_point_array("reaction_force"), nullptr);
  EXPECT_EQ(vtu.find_cell_array("block"), nullptr);
  const double lambda = 1.0417885347182534, E_zz = 0.5 * (lambda * lambda - 1.0);
  for (const output::VtuArray* e :
       {vtu.find_point_array("strain"), vtu.find_cell_array("cell_strain")}) {
    ASSERT_NE(e, nullptr);
    for (std::size_t k = 0; 6 * k < e->values.size(); ++k) {
      EXPECT_NEAR(e->values[6 * k + 2], E_zz, 1e-10);
      EXPECT_NEAR(e->values[6 * k + 0], 0.0, 1e-10);
      EXPECT_NEAR(e->values[6 * k + 3], 0.0, 1e-10);
    }
  }
  // The t = 0 frame has the same fields, all zero.
  const output::VtuFile first = output::read_vtu(out / frames.front().file);
  const output::VtuArray* e0 = first.find_point_array("strain");
  ASSERT_NE(e0, nullptr);
  for (double v : e0->values) EXPECT_EQ(v, 0.0);
}

TEST(OutputFields, UnknownFieldNamesTheEntry) {
  YAML::Node fields;
  fields.push_back("displacement");
  fields.push_back("von_mises_stres");
  try {
    problem::RunOptions options;
    options.write_files = false;
    problem::run(bar_with_output("fields", fields), options);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown output field 'von_mises_stres'"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("von_mises_stress"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("output.fields[1]"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mortise
