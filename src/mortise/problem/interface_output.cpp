#include "mortise/problem/interface_output.h"

#include <algorithm>

#include "mortise/base/error.h"
#include "mortise/output/field.h"

namespace mortise::problem {
namespace {

Index position(std::span<const Index> sorted, Index global) {
  const auto it = std::lower_bound(sorted.begin(), sorted.end(), global);
  MORTISE_CHECK(it != sorted.end() && *it == global,
                "internal error: surface node {} is not among the surface's nodes", global);
  return static_cast<Index>(it - sorted.begin());
}

std::vector<Index> sorted_nodes(std::span<const mortar::FaceNodes> faces) {
  std::vector<Index> nodes;
  for (const mortar::FaceNodes& f : faces) {
    const auto ids = f.node_ids();
    nodes.insert(nodes.end(), ids.begin(), ids.end());
  }
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  return nodes;
}

/// Flattens per-node vectors into 3 doubles per node.
std::vector<double> flatten(std::span<const Vec3> v) {
  std::vector<double> out(3 * v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int c = 0; c < 3; ++c) out[3 * i + c] = v[i][c];
  return out;
}

}  // namespace

mesh::Mesh surface_mesh(const mesh::Mesh& mesh, std::span<const mortar::FaceNodes> faces,
                        std::span<const Index> nodes) {
  mesh::Mesh surface;
  surface.coordinates.resize(3 * nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i)
    for (int c = 0; c < 3; ++c) surface.coordinates[3 * i + c] = mesh.coordinates[3 * nodes[i] + c];
  for (const mortar::FaceNodes& f : faces) {
    auto it = std::find_if(surface.blocks.begin(), surface.blocks.end(),
                           [&](const mesh::Block& b) { return b.type == f.type; });
    if (it == surface.blocks.end()) {
      mesh::Block b;
      b.type = f.type;
      b.name = std::string(fem::name(f.type));
      b.id = static_cast<int>(surface.blocks.size()) + 1;
      surface.blocks.push_back(std::move(b));
      it = surface.blocks.end() - 1;
    }
    for (Index g : f.node_ids()) it->connectivity.push_back(position(nodes, g));
  }
  return surface;
}

std::string file_stem(const std::string& name) {
  std::string out;
  for (char c : name) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '-' || c == '_' || c == '.';
    if (keep)
      out += c;
    else if (!out.empty() && out.back() != '_')
      out += '_';
  }
  while (!out.empty() && (out.back() == '_' || out.back() == '.')) out.pop_back();
  return out.empty() ? std::string("interface") : out;
}

InterfaceOutput::InterfaceOutput(const std::filesystem::path& directory,
                                 const InterfaceSystem& system, const mesh::Mesh& mesh,
                                 std::optional<double> resume_up_to)
    : system_(system) {
  output::VtuOptions options;
  options.write_block_ids = false;
  for (const tying::TyingInterface& ti : system.tying_interfaces()) {
    Surface s;
    s.nodes = sorted_nodes(ti.slave_faces);
    s.mesh = surface_mesh(mesh, ti.slave_faces, s.nodes);
    if (resume_up_to)
      s.writer.emplace(directory, "interface_" + file_stem(ti.name), options, *resume_up_to);
    else
      s.writer.emplace(directory, "interface_" + file_stem(ti.name), options);
    ties_.push_back(std::move(s));
  }
  for (const auto& ci : system.contact_interfaces()) {
    Surface s;
    s.nodes = ci->surfaces().slave_nodes;
    s.mesh = surface_mesh(mesh, ci->surfaces().slave_faces, s.nodes);
    if (resume_up_to)
      s.writer.emplace(directory, "interface_" + file_stem(ci->name()), options, *resume_up_to);
    else
      s.writer.emplace(directory, "interface_" + file_stem(ci->name()), options);
    contacts_.push_back(std::move(s));
  }
}

void InterfaceOutput::write(double time, std::span<const double> u,
                            std::span<const InterfaceState> ties,
                            std::span<const contact::ContactState> contacts) {
  const auto displacement = [&](const Surface& s) {
    std::vector<double> d(3 * s.nodes.size());
    for (std::size_t i = 0; i < s.nodes.size(); ++i)
      for (int c = 0; c < 3; ++c) d[3 * i + c] = u[3 * s.nodes[i] + c];
    return d;
  };
  for (std::size_t t = 0; t < ties_.size() && t < ties.size(); ++t) {
    Surface& s = ties_[t];
    const tying::TyingInterface& ti = system_.tying_interfaces()[t];
    const std::vector<double> d = displacement(s);
    std::vector<double> z(3 * s.nodes.size(), 0.0), jump(3 * s.nodes.size(), 0.0);
    std::vector<std::int32_t> has(s.nodes.size(), 0);
    for (std::size_t k = 0; k < ti.kept.size(); ++k) {
      const Index i = position(s.nodes, ti.kept[k]);
      has[i] = 1;
      for (int c = 0; c < 3; ++c) {
        if (3 * k + c < ties[t].multipliers.size()) z[3 * i + c] = ties[t].multipliers[3 * k + c];
        if (3 * k + c < ties[t].jumps.size()) jump[3 * i + c] = ties[t].jumps[3 * k + c];
      }
    }
    const std::vector<output::Field> fields = {
        output::point_field("displacement", 3, std::span<const double>(d)),
        output::point_field("lagrange_multiplier", 3, std::span<const double>(z)),
        output::point_field("jump", 3, std::span<const double>(jump)),
        output::point_field("has_multiplier", 1, std::span<const std::int32_t>(has)),
    };
    s.writer->write_step(time, s.mesh, fields);
  }
  for (std::size_t c = 0; c < contacts_.size() && c < contacts.size(); ++c) {
    Surface& s = contacts_[c];
    const contact::ContactState& st = contacts[c];
    MORTISE_CHECK(st.slave_nodes.size() == s.nodes.size(),
                  "internal error: contact state of '{}' does not match its surface",
                  system_.contact_interfaces()[c]->name());
    const std::vector<double> d = displacement(s);
    const std::vector<double> z = flatten(st.multiplier), traction = flatten(st.traction),
                              surface = flatten(st.surface_traction), normal = flatten(st.normal),
                              force = flatten(st.slave_force), line = flatten(st.line_traction),
                              point = flatten(st.point_force);
    const std::vector<std::int32_t> classes(st.multiplier_class.begin(), st.multiplier_class.end());
    const std::vector<std::int32_t> status(st.carries_force.begin(), st.carries_force.end());
    const std::vector<std::int32_t> active(st.active.begin(), st.active.end());
    const std::vector<output::Field> fields = {
        output::point_field("displacement", 3, std::span<const double>(d)),
        output::point_field("contact_pressure", 1, std::span<const double>(st.pressure)),
        output::point_field("contact_traction", 3, std::span<const double>(traction)),
        output::point_field("contact_status", 1, std::span<const std::int32_t>(status)),
        output::point_field("contact_force", 3, std::span<const double>(force)),
        output::point_field("normal_gap", 1, std::span<const double>(st.normal_gap)),
        output::point_field("normal", 3, std::span<const double>(normal)),
        output::point_field("lagrange_multiplier", 3, std::span<const double>(z)),
        output::point_field("active", 1, std::span<const std::int32_t>(active)),
        output::point_field("weighted_gap", 1, std::span<const double>(st.weighted_gap)),
        output::point_field("mortar_gap", 1, std::span<const double>(st.mortar_gap)),
        output::point_field("multiplier_class", 1, std::span<const std::int32_t>(classes)),
        output::point_field("surface_traction", 3, std::span<const double>(surface)),
        output::point_field("line_traction", 3, std::span<const double>(line)),
        output::point_field("point_force", 3, std::span<const double>(point)),
    };
    s.writer->write_step(time, s.mesh, fields);
  }
}

}  // namespace mortise::problem
