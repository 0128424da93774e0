// Every example input runs to completion and passes its own checks (the inputs are regression
// tests); the command-line program reports the same through its exit code.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "run_example.h"

namespace mortise {
namespace {

using example_test::run_example;
using example_test::scratch_dir;
using example_test::source_dir;

class Example : public ::testing::TestWithParam<const char*> {};

TEST_P(Example, RunsAndPassesItsChecks) {
  run_example(GetParam(), std::nullopt);
}

// The contact patch tests leave the formulation to the default, which is mortar there (the slave
// face lies on the master), except for the swapped one (point_line_surface: the slave's rim
// reaches beyond the master). Each must pass the same checks with the other formulation: point,
// line and surface multipliers (the slave's rim as line and point nodes) and classical mortar.
class ExamplePointLineSurface : public ::testing::TestWithParam<const char*> {};

TEST_P(ExamplePointLineSurface, RunsAndPassesItsChecks) {
  run_example(GetParam(), contact::Formulation::point_line_surface);
}

class ExampleMortar : public ::testing::TestWithParam<const char*> {};

TEST_P(ExampleMortar, RunsAndPassesItsChecks) {
  run_example(GetParam(), contact::Formulation::mortar);
}

const auto param_name = [](const ::testing::TestParamInfo<const char*>& test_info) {
  std::string n = test_info.param;
  for (char& c : n)
    if (c == '/') c = '_';
  return n;
};

// contact_patch_hex8 has its point_line_surface variant as an example input (_pls).
INSTANTIATE_TEST_SUITE_P(ContactPatch, ExamplePointLineSurface,
                         ::testing::Values("contact_patch/contact_patch_hex20",
                                           "contact_patch/contact_patch_hex27",
                                           "contact_patch/contact_patch_tet4",
                                           "contact_patch/contact_patch_tet10",
                                           "contact_patch/contact_patch_mixed"),
                         param_name);

INSTANTIATE_TEST_SUITE_P(ContactPatch, ExampleMortar,
                         ::testing::Values("contact_patch/contact_patch_hex8_swapped"), param_name);

INSTANTIATE_TEST_SUITE_P(
    All, Example,
    ::testing::Values("cantilever", "cantilever_large", "uniaxial_tension_svk",
                      "uniaxial_compression_neohooke", "gmsh_uniaxial",
                      "curved_tie/curved_tie_tet10", "curved_tie/curved_tie_hex20",
                      "curved_tie/curved_tie_hex27", "contact_patch/contact_patch_hex8",
                      "contact_patch/contact_patch_hex8_swapped",
                      "contact_patch/contact_patch_hex20", "contact_patch/contact_patch_hex27",
                      "contact_patch/contact_patch_tet4", "contact_patch/contact_patch_tet10",
                      "contact_patch/contact_patch_mixed", "contact_patch/contact_patch_hex8_pls",
                      "contact_patch/contact_patch_hex8_pls_saddle", "hertz", "ironing", "punch"),
    [](const ::testing::TestParamInfo<const char*>& test_info) {
      std::string n = test_info.param;
      for (char& c : n)
        if (c == '/') c = '_';
      return n;
    });

int run_cli(const std::string& arguments) {
  const std::string command = std::string(MORTISE_BINARY) + " " + arguments + " > /dev/null 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(CommandLine, ExitCodeReflectsChecks) {
  const auto dir = scratch_dir("cli");
  const auto input = source_dir / "examples/uniaxial_tension_svk/uniaxial_tension_svk.yaml";
  EXPECT_EQ(run_cli("run " + input.string() + " -q -o " + dir.string()), 0);
  EXPECT_EQ(run_cli("check " + input.string()), 0);
  // The same input with a wrong expectation must fail with exit code 1.
  std::string text;
  {
    std::ifstream in(input);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string good = "expect: 1000,";
  const auto at = text.find(good);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, good.size(), "expect: 1000.001,");
  const auto bad_input = dir / "wrong_expectation.yaml";
  std::filesystem::create_directories(dir);
  std::ofstream(bad_input) << text;
  EXPECT_EQ(run_cli("run " + bad_input.string() + " -q -o " + (dir / "bad").string()), 1);
  EXPECT_EQ(run_cli("--version"), 0);
  EXPECT_EQ(run_cli("--help"), 0);
}

}  // namespace
}  // namespace mortise
