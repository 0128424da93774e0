// libFuzzer target: a YAML problem file (docs/reliability.md, "Coverage-guided fuzzing"). Parsing
// and validation (input::parse_problem), and, when every mesh part is a generated box, the checks
// against the mesh as `mortise check` does them: boxes generated (coarse) and merged under their
// part names, derived sets, input::validate_against_mesh. Mesh files named by the input
// are read by the other targets; here they only have to exist (paths relative to the current
// folder, or absolute as in the seed corpus).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>

#include "common.h"
#include "mortise/input/input_reader.h"
#include "mortise/mesh/box_generator.h"
#include "mortise/mesh/merge.h"
#include "mortise/mesh/validate.h"

namespace {

using namespace mortise;

/// Builds the mesh of an input made of boxes only; false otherwise. The names of blocks and sets
/// do not depend on the divisions, so each box gets at most 2 cells per direction (fast).
bool build_boxes(const input::ProblemConfig& config, mesh::Mesh& mesh) {
  for (const input::MeshPart& part : config.mesh)
    if (!std::holds_alternative<input::BoxMesh>(part.source)) return false;
  for (const input::MeshPart& part : config.mesh) {
    const auto& box = std::get<input::BoxMesh>(part.source);
    mesh::BoxSpec spec;
    spec.min = box.min;
    spec.max = box.max;
    for (int k = 0; k < 3; ++k) spec.divisions[k] = std::min<Index>(box.divisions[k], 2);
    spec.type = box.element;
    const mesh::Mesh piece = mesh::generate_box(spec);
    mesh::validate(piece, "fuzz box");
    mesh::append_mesh(mesh, piece, part.name.empty() ? std::string() : part.name + ".");
  }
  for (const input::DerivedSet& d : config.sets) {
    if (!mesh.find_side_set(d.from.name) && !mesh.find_node_set(d.from.name)) return false;
    if (mesh.find_side_set(d.name) || mesh.find_node_set(d.name)) return false;
    mesh::derive_set(mesh, d.name, d.from.name, d.min, d.max, d.inside);
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  mortise::fuzz::expect_clean([&] {
    const input::ProblemConfig config = input::parse_problem(text, "fuzz.yaml");
    mesh::Mesh mesh;
    if (build_boxes(config, mesh)) input::validate_against_mesh(config, mesh);
  });
  return 0;
}
