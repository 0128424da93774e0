#pragma once
// Each interface's own surface output: its slave surface as a VTU series
// <directory>/interface_<name>.pvd (+ interface_<name>_<step>.vtu), so ParaView shows multipliers,
// tractions and gaps on the surface they live on instead of smeared through the volume.
//
// Point data, tying: displacement, lagrange_multiplier, jump (u_s - P u), has_multiplier.
// Point data, contact (docs/input.md lists them): contact_pressure and contact_traction (the nodal
// contact force over the node's tributary area, whatever multiplier carries it: the one field to
// colour by), contact_status (1 where the node takes a force), contact_force, normal_gap (the
// geometric gap), normal; the formulation's own: lagrange_multiplier (z), active (the node's
// multiplier in the active set), weighted_gap, mortar_gap, multiplier_class, surface_traction,
// line_traction, point_force.
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mortise/contact/contact_interface.h"
#include "mortise/mesh/mesh.h"
#include "mortise/output/pvd_writer.h"
#include "mortise/problem/interface_system.h"

namespace mortise::problem {

/// The surface mesh of some faces: the faces' nodes renumbered in the order of `nodes` (sorted
/// global ids, each face node among them), one block per face type.
mesh::Mesh surface_mesh(const mesh::Mesh& mesh, std::span<const mortar::FaceNodes> faces,
                        std::span<const Index> nodes);

/// A file-system friendly form of an interface name ("interfaces[0]" -> "interfaces_0").
std::string file_stem(const std::string& name);

class InterfaceOutput {
 public:
  /// `resume_up_to` (restart): continue the series in `directory`, keeping their frames with
  /// time <= it; otherwise they are started afresh.
  InterfaceOutput(const std::filesystem::path& directory, const InterfaceSystem& system,
                  const mesh::Mesh& mesh, std::optional<double> resume_up_to = std::nullopt);

  /// Writes every interface at `time` (the first call, at t = 0 with the reference results of
  /// step_results.h, gives frame 0 as in the volume series): u the displacements (3 per mesh node),
  /// `ties` the tying interfaces' states (InterfaceSystem::evaluate), `contacts` the contact
  /// interfaces' states.
  void write(double time, std::span<const double> u, std::span<const InterfaceState> ties,
             std::span<const contact::ContactState> contacts);

 private:
  struct Surface {
    mesh::Mesh mesh;
    std::vector<Index> nodes;  ///< global id of each surface node
    std::optional<output::VtuSeriesWriter> writer;
  };
  const InterfaceSystem& system_;
  std::vector<Surface> ties_, contacts_;
};

}  // namespace mortise::problem
