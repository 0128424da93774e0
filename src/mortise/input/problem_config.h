#pragma once
// ProblemConfig: the whole problem description, parsed once from YAML into typed values.
//
// The schema is documented key by key in docs/input.md; input_reader.h fills these structs and
// validates them. Nothing downstream looks keys up by string. Names that refer to mesh entities
// (blocks, node sets, side sets) are kept as Reference, which remembers where in the input file
// the name was written, so that errors found once the mesh is loaded point at the right line.
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "mortise/base/error.h"
#include "mortise/base/function.h"
#include "mortise/base/types.h"
#include "mortise/contact/contact_settings.h"
#include "mortise/fem/cell_type.h"
#include "mortise/fem/nodal_projection.h"
#include "mortise/mechanics/material.h"
#include "mortise/meshio/gmsh_reader.h"
#include "mortise/mortar/multiplier_basis.h"
#include "mortise/solver/constraint_solution.h"
#include "mortise/solver/linear_solver.h"
#include "mortise/solver/newton.h"
#include "mortise/tying/tying_interface.h"

namespace mortise::input {

/// A name written in the input file (a block, set, material or body), with where it was written.
struct Reference {
  std::string name;      ///< as written, e.g. "beam.xmin"
  SourceLocation where;  ///< file:line:column of the name
  std::string key_path;  ///< e.g. "boundary_conditions[2].set"
};

// ---------------------------------------------------------------------------------------------
// mesh

/// A structured box [min, max] split into divisions[i] cells along axis i. The generated mesh has
/// one block "box" and side sets (and node sets) xmin, xmax, ymin, ymax, zmin, zmax.
struct BoxMesh {
  Vec3 min = Vec3::Zero();
  Vec3 max = Vec3::Ones();
  std::array<Index, 3> divisions = {1, 1, 1};
  fem::CellType element = fem::CellType::hex8;
};

enum class MeshFileFormat : unsigned char { gmsh_msh, gmsh_geo, exodus };

/// A mesh read from a file. .msh (Gmsh 2.2 / 4.1), .geo (meshed on the fly by Gmsh), .exo/.e.
struct MeshFile {
  std::filesystem::path path;  ///< resolved: relative paths are relative to the input file
  MeshFileFormat format = MeshFileFormat::gmsh_msh;
  int order = 1;               ///< .geo only: element order (1 or 2)
  std::optional<double> size;  ///< .geo only: characteristic length (Mesh.MeshSizeMax)
  double size_factor = 1.0;    ///< .geo only: multiplies every mesh size (Mesh.MeshSizeFactor)
  /// .geo only: "as_file" (default), "tetrahedra", or "hexahedra" (all-hex by subdivision).
  meshio::GmshVolumeElements elements = meshio::GmshVolumeElements::as_file;
  bool serendipity = false;  ///< .geo only, order 2: hex20/quad8 (incomplete) instead of hex27
};

struct Translate {
  Vec3 offset = Vec3::Zero();
};
/// Right-handed rotation by angle_degrees about the line through point along axis (unit).
struct Rotate {
  Vec3 axis = Vec3::UnitZ();
  double angle_degrees = 0.0;
  Vec3 point = Vec3::Zero();
};
/// x -> point + factors .* (x - point). All factors > 0.
struct Scale {
  Vec3 factors = Vec3::Ones();
  Vec3 point = Vec3::Zero();
};
using Transform = std::variant<Translate, Rotate, Scale>;

/// One mesh part. Its blocks and sets are referred to as "<name>.<set>"; a single unnamed part's
/// names are used unprefixed (see qualified_name()).
struct MeshPart {
  std::string name;  ///< "" only for a single unnamed part
  SourceLocation where;
  std::variant<BoxMesh, MeshFile> source;
  std::vector<Transform> transforms;  ///< applied in order after generating / reading
  /// File parts: keep only these blocks of the file (names as in the file; empty = all).
  std::vector<Reference> blocks;
};

/// "<part>.<local>", or just local for an unnamed part.
inline std::string qualified_name(const MeshPart& part, const std::string& local) {
  return part.name.empty() ? local : part.name + "." + local;
}

/// A set made from another one by position: the faces (side set) or nodes (node set) of `from`
/// whose centroid (faces) or position (nodes) lies inside, or outside, an axis-aligned box. A
/// side set also yields the node set of its faces' nodes, under the same name.
struct DerivedSet {
  std::string name;
  SourceLocation where;
  Reference from;
  Vec3 min = Vec3::Zero(), max = Vec3::Zero();
  bool inside = true;
};

// ---------------------------------------------------------------------------------------------
// materials and bodies

/// A material of the input file: its name and the law with its parameters (mechanics owns the
/// laws and their parameter lists; see mechanics/material_registry.h).
struct NamedMaterial {
  std::string name;
  SourceLocation where;
  mechanics::Material material;
};

/// A deformable body: one or more mesh blocks with one material.
struct Body {
  std::string name;
  SourceLocation where;
  std::vector<Reference> blocks;
  Reference material;
  std::size_t material_index = 0;  ///< into ProblemConfig::materials
};

// ---------------------------------------------------------------------------------------------
// boundary conditions and loads

/// A prescribed scalar: the function of (x, t); numbers are additionally scaled by the load
/// factor t / end_time unless the input says `ramp: false` (tables and expressions never are).
struct PrescribedValue {
  ScalarFunction function;
  bool scaled_by_load_factor = false;

  double evaluate(const Vec3& x, double t, double load_factor) const {
    const double f = function.evaluate(x, t);
    return scaled_by_load_factor ? load_factor * f : f;
  }
};

/// Dirichlet condition u_c(x, t) = value on the nodes of a node set or side set.
struct DirichletCondition {
  SourceLocation where;
  Reference set;                                           ///< node set or side set
  std::array<bool, 3> components = {false, false, false};  ///< x, y, z constrained
  PrescribedValue value;
};

/// Pressure p on a side set: traction t = -p n (positive p pushes into the body). A follower
/// pressure acts on the current normal.
struct PressureLoad {
  Reference side_set;
  PrescribedValue value;
  bool follower = true;
};

/// Dead traction vector (force per reference area) on a side set.
struct TractionLoad {
  Reference side_set;
  std::array<PrescribedValue, 3> vector;
};

/// Body force (force per reference volume) on a body.
struct BodyForceLoad {
  Reference body;
  std::size_t body_index = 0;  ///< into ProblemConfig::bodies
  std::array<PrescribedValue, 3> vector;
};

struct Load {
  SourceLocation where;
  std::variant<PressureLoad, TractionLoad, BodyForceLoad> kind;
};

// ---------------------------------------------------------------------------------------------
// time steps, solver, output

/// Load-step schedule. `end_time: T, n_steps: n` expands to times T/n, 2T/n, ..., T.
struct StepsConfig {
  std::vector<double> times = {1.0};  ///< strictly increasing, > 0; the last one is end_time
  int max_cutbacks = 5;               ///< step halvings allowed when Newton fails
  /// Each step starts from the extrapolation of the last two converged states (`predictor:
  /// extrapolate`) instead of the last one (`none`).
  bool extrapolate = false;
  double end_time() const { return times.back(); }
  /// t / end_time: the factor scaling constant loads and displacements.
  double load_factor(double t) const { return t / end_time(); }
};

struct SolverConfig {
  solver::NewtonSettings newton;
  solver::LinearSolverSettings linear;
  int threads = 0;  ///< 0 = all cores
};

struct OutputConfig {
  std::filesystem::path directory = "results";  ///< resolved against the input file's directory
  bool vtu = true;
  bool exodus = false;
  int every = 1;  ///< write every n-th converged step (the last one is always written)
  /// Fields of the volume output (problem/output_fields.h names them); empty: all of them.
  std::vector<Reference> fields;
  /// How nodal stresses and strains are recovered from the quadrature points.
  fem::NodalRecovery stress_recovery = fem::NodalRecovery::l2_projection;
};

// ---------------------------------------------------------------------------------------------
// interfaces: mesh tying and contact

enum class InterfaceKind : unsigned char { tying, contact };

/// A mortar interface between slave and master side sets.
struct InterfaceConfig {
  std::string name;  ///< given, or "interfaces[i]"
  SourceLocation where;
  InterfaceKind kind = InterfaceKind::tying;
  std::vector<Reference> slave;   ///< side sets (non-mortar side, carries the multipliers)
  std::vector<Reference> master;  ///< side sets (mortar side)
  mortar::MultiplierKind multiplier = mortar::MultiplierKind::dual;
  /// condensation (default with dual multipliers) or saddle_point (default and the only choice
  /// with standard multipliers)
  solver::ConstraintSolution solution = solver::ConstraintSolution::condensation;
  int integration_degree = 0;  ///< triangle rule degree on the integration cells; 0 = automatic
  // tying
  tying::CrosspointTreatment crosspoints = tying::CrosspointTreatment::automatic;
  std::vector<Reference> no_multiplier;  ///< node/side sets whose slave nodes carry no multiplier
  double search_margin = 0.1;            ///< tying: accepted gap, x the face size
  // contact
  contact::ContactSettings contact;
  /// point_line_surface: node/side sets whose nodes are forced into a multiplier class.
  std::vector<Reference> vertex_nodes, edge_nodes, surface_nodes;
};

// ---------------------------------------------------------------------------------------------
// checks: the input file as a regression test

enum class CheckQuantity : unsigned char {
  displacement,
  stress,
  reaction,
  interface_jump,
  // contact interfaces
  contact_traction,      ///< traction (force / tributary area) at the slave nodes in contact
  line_traction,         ///< line multipliers' line load at the active line nodes
  slave_contact_force,   ///< total contact force on the slave side (one vector)
  master_contact_force,  ///< total contact force on the master side (one vector)
  normal_gap,            ///< geometric gap at the slave nodes over the master side (scalar)
  mortar_gap,            ///< weighted gap / D_jj at the covered slave nodes (scalar)
  penetration,           ///< largest geometric penetration, max(0, -normal_gap) (scalar, one value)
  active_nodes,          ///< number of active slave nodes (scalar, one value)
  // the whole model
  equilibrium,  ///< |sum of loads + sum of reactions| / forces (scalar, one value, no target)
};

/// Components. displacement: x y z magnitude; stress (Cauchy): xx yy zz xy yz xz von_mises;
/// reaction and contact forces: x y z magnitude; contact_traction: x y z magnitude normal (the
/// component along the slave normal, positive in compression); scalars: value.
enum class CheckComponent : unsigned char {
  x,
  y,
  z,
  magnitude,
  xx,
  yy,
  zz,
  xy,
  yz,
  xz,
  von_mises,
  normal,
  value,
};

/// Whether a quantity is a scalar (its component is `value`, which may be left out).
bool is_scalar(CheckQuantity quantity);
/// Whether a quantity belongs to a contact interface (and needs `interface:`).
bool is_contact_quantity(CheckQuantity quantity);

/// spread: (max - min) / max(|max|, |min|), 0 for equal values: a field that must be constant.
enum class CheckReduction : unsigned char { all, max, min, mean, max_abs, sum, spread };

enum class CheckLocation : unsigned char { nodes, quadrature_points };

enum class CheckTargetKind : unsigned char { body, block, set, interface, model };

/// A check evaluated after the run: reduce the quantity over the target and compare with expect.
/// Passes when |value - expect| <= max(abs_tol, rel_tol * |expect|) (for reduction `all`: every
/// value). reaction is the sum of the reaction forces over the set's nodes (no reduction).
struct Check {
  std::string name;  ///< given, or "checks[i]"
  SourceLocation where;
  CheckQuantity quantity = CheckQuantity::displacement;
  CheckComponent component = CheckComponent::x;
  CheckTargetKind target_kind = CheckTargetKind::body;
  Reference target;            ///< a body name, block name or node/side set name
  std::size_t body_index = 0;  ///< into ProblemConfig::bodies when target_kind == body
  std::size_t interface_index =
      0;  ///< into ProblemConfig::interfaces when target_kind == interface
  CheckLocation at = CheckLocation::nodes;
  CheckReduction reduction = CheckReduction::all;
  double expect = 0.0;
  double rel_tol = 0.0;
  double abs_tol = 0.0;

  bool passes(double value) const;
};

// ---------------------------------------------------------------------------------------------

struct ProblemConfig {
  std::filesystem::path source;  ///< the input file ("" when parsed from a string without one)
  std::string title;
  std::vector<MeshPart> mesh;
  std::vector<DerivedSet> sets;
  std::vector<NamedMaterial> materials;
  std::vector<Body> bodies;
  std::vector<DirichletCondition> boundary_conditions;
  std::vector<Load> loads;
  std::vector<InterfaceConfig> interfaces;
  StepsConfig steps;
  SolverConfig solver;
  OutputConfig output;
  std::vector<Check> checks;

  const mechanics::Material& material_of(const Body& body) const {
    return materials[body.material_index].material;
  }
};

/// Every value of each enum, in declaration order (for parsing and messages).
inline constexpr std::array all_check_quantities = {CheckQuantity::displacement,
                                                    CheckQuantity::stress,
                                                    CheckQuantity::reaction,
                                                    CheckQuantity::interface_jump,
                                                    CheckQuantity::contact_traction,
                                                    CheckQuantity::line_traction,
                                                    CheckQuantity::slave_contact_force,
                                                    CheckQuantity::master_contact_force,
                                                    CheckQuantity::normal_gap,
                                                    CheckQuantity::mortar_gap,
                                                    CheckQuantity::penetration,
                                                    CheckQuantity::active_nodes,
                                                    CheckQuantity::equilibrium};
inline constexpr std::array all_interface_kinds = {InterfaceKind::tying, InterfaceKind::contact};
inline constexpr std::array all_check_components = {
    CheckComponent::x,    CheckComponent::y,  CheckComponent::z,         CheckComponent::magnitude,
    CheckComponent::xx,   CheckComponent::yy, CheckComponent::zz,        CheckComponent::xy,
    CheckComponent::yz,   CheckComponent::xz, CheckComponent::von_mises, CheckComponent::normal,
    CheckComponent::value};
inline constexpr std::array all_check_reductions = {
    CheckReduction::all,     CheckReduction::max, CheckReduction::min,   CheckReduction::mean,
    CheckReduction::max_abs, CheckReduction::sum, CheckReduction::spread};
inline constexpr std::array all_check_locations = {CheckLocation::nodes,
                                                   CheckLocation::quadrature_points};

/// Names used in input files and messages.
std::string_view name(CheckQuantity quantity);
std::string_view name(CheckComponent component);
std::string_view name(CheckReduction reduction);
std::string_view name(CheckLocation location);
std::string_view name(InterfaceKind kind);

/// Voigt index (XX YY ZZ XY YZ XZ = 0..5) of a stress component, or the axis (0..2) of x/y/z;
/// -1 for magnitude and von_mises.
int component_index(CheckComponent component);

}  // namespace mortise::input
