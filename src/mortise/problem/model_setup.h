#pragma once
// From a validated configuration to the model a run solves: the mesh of all parts, the solid
// model's description (bodies, materials, conditions, loads resolved against the mesh) and, on
// several processes, the partition of the cells.
#include "mortise/input/problem_config.h"
#include "mortise/mesh/mesh.h"
#include "mortise/mesh/partition.h"
#include "mortise/problem/solid_model.h"

namespace mortise::problem {

/// Builds the mesh of all parts (generated or read, transformed, appended with "<part>." names)
/// and validates it (throws mortise::Error / InputError naming the source).
mesh::Mesh build_mesh(const input::ProblemConfig& config);

/// The mesh's cells split into `n_parts` parts (PT-Scotch on the cell dual graph, computed by
/// process 0 and given to every process, so all agree). Cells of bodies that share no face
/// (tied, in contact) are still balanced over the parts. Throws mortise::Error when a part gets
/// no cell (fewer cells than processes) or no partitioner is available.
mesh::MeshPartition partition_mesh(const mesh::Mesh& mesh, int n_parts);

/// Resolves the configuration's names against the mesh into the model's description.
SolidModelDescription describe_model(const input::ProblemConfig& config, const mesh::Mesh& mesh);

}  // namespace mortise::problem
