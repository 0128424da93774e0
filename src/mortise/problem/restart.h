#pragma once
// Restart files (issue 13, docs/reliability.md "Restart"): after every converged step a run
// writes <DIR>/restart.bin, and `mortise run FILE -o DIR --restart` continues from it.
//
// The file holds what the next step needs to continue exactly as the uninterrupted run would:
// the load stepping's position (step, time, target, increment and cutbacks of the target), the
// solver's state vector (displacements and any saddle-point multipliers), every contact
// interface's committed state (ContactInterface::Snapshot) and the contact tangent's pattern
// union (InterfaceSystem::PatternSnapshot: it decides the linear solver's ordering); and what the
// restart is checked against: a copy of the input file's text with its hash, the expanded step
// times, and a fingerprint of the mesh (node and cell counts, hashes of coordinates and
// connectivity).
//
// Layout: the line "MORTISE-RESTART 1\n", the header's length in bytes (8 bytes, little
// endian), the header (JSON, nlohmann), then the binary arrays (doubles in the machine's byte
// order, recorded in the header, little endian on every platform Mortise builds on), whose
// offsets, sizes and FNV-1a hash the header lists. Written to restart.bin.tmp and renamed.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mortise/contact/contact_interface.h"
#include "mortise/input/problem_config.h"
#include "mortise/mesh/mesh.h"
#include "mortise/problem/interface_system.h"

namespace mortise::problem {

inline constexpr const char* restart_file_name = "restart.bin";

/// 64-bit FNV-1a of some bytes (continuing from `hash`).
std::uint64_t fnv1a(const void* data, std::size_t size, std::uint64_t hash = 0xcbf29ce484222325ULL);

/// What a restart compares of the mesh.
struct MeshFingerprint {
  Index nodes = 0, cells = 0;
  std::uint64_t coordinates = 0;   ///< the coordinates' bytes
  std::uint64_t connectivity = 0;  ///< block names, cell types and connectivity
};
MeshFingerprint fingerprint(const mesh::Mesh& mesh);

struct RestartPoint {
  // Where the load stepping stands (solver::StepRecord / SteppingStart).
  int step = 0;
  double time = 0;
  std::size_t next_target = 0;
  double increment = 0;
  int target_cutbacks = 0;
  int max_cutbacks_used = 0;  ///< the most cutbacks any completed step needed
  // What the state belongs to.
  std::string input_text;  ///< the input file's content
  std::vector<double> times;
  int max_cutbacks = 0;
  MeshFingerprint mesh;
  int processes = 1;  ///< MPI processes of the run (its VTU results are in that many pieces)
  // The state.
  std::vector<double> state;  ///< the solver's unknowns x
  struct Contact {
    std::string name;
    contact::ContactInterface::Snapshot snapshot;
  };
  std::vector<Contact> contacts;
  InterfaceSystem::PatternSnapshot pattern;  ///< the contact tangent's pattern union (read)
};

/// Writes the restart file atomically (temporary + rename) with `pattern` as the contact
/// tangent's pattern (point.pattern is not read: the system's own is written, not a copy). The
/// arrays are written from where they are, with no payload buffer. Throws OutputError.
void write_restart(const std::filesystem::path& path, const RestartPoint& point,
                   const InterfaceSystem::PatternSnapshot& pattern);

/// Reads a restart file; throws mortise::Error naming the file when it is missing, damaged or
/// of another format version.
RestartPoint read_restart(const std::filesystem::path& path);

/// The differences between the run stored in a restart file and the input now given.
struct RestartComparison {
  std::vector<std::string> refused;  ///< changes a restart cannot honour (empty: it may go on)
  std::vector<std::string> notes;    ///< changes it can (printed)
};

/// Compares the stored input (text, step times, mesh) with `config` (read from `text`) and its
/// mesh. Allowed: `title`, `output` and `checks` (they do not change the solution), and in
/// `steps` later times and more cutbacks (the times up to the restart point and the end time
/// kept, since loads ramp with t / end_time; max_cutbacks not below what a completed step used).
/// Everything else, and any change of the mesh, is refused.
RestartComparison compare_with_restart(const RestartPoint& point, const std::string& text,
                                       const input::ProblemConfig& config,
                                       const MeshFingerprint& mesh);

/// The input file's text (for the restart file and its comparison); empty without a file.
std::string input_text(const input::ProblemConfig& config);

/// A restart's checks that need the built problem: the input and mesh compared with the stored
/// run (compare_with_restart, its notes logged), the state's sizes, the process count of the
/// stored VTU pieces, and something left to do. Throws mortise::Error (exit code 3) listing
/// what cannot be honoured.
void check_restart(const RestartPoint& point, const std::filesystem::path& file,
                   const std::string& text, const input::ProblemConfig& config,
                   const mesh::Mesh& mesh, const InterfaceSystem& system);

}  // namespace mortise::problem
