#include "mortise/solver/processes.h"

#include <cstdint>
#include <cstdlib>

#include "mortise/base/error.h"

#if MORTISE_HAVE_PETSC
#include "mortise/solver/petsc_runtime.h"
#endif

namespace mortise::solver {

namespace {
int rank = 0;
int count = 1;
}  // namespace

#if MORTISE_HAVE_PETSC
namespace petsc {

void check(PetscErrorCode code, std::string_view what) {
  if (code == 0) return;
  const char* text = nullptr;
  char* specific = nullptr;
  PetscErrorMessage(code, &text, &specific);
  throw Error(fmt::format("PETSc failed in {}: {}{}{}", what, text ? text : "unknown error",
                          specific && *specific ? ": " : "", specific ? specific : ""));
}

namespace {
class Runtime {
 public:
  static void ensure() { static Runtime runtime; }

 private:
  Runtime() {
    // PETSc keeps argv: static storage. Its signal handlers would take over SIGSEGV, SIGFPE, ...
    // from the program (and its SIGINT handling); its errors are returned, not printed.
    static char program[] = "mortise";
    static char no_signals[] = "-no_signal_handler";
    static char* args[] = {program, no_signals, nullptr};
    int argc = 2;
    char** argv = args;
    check(PetscInitialize(&argc, &argv, nullptr, nullptr), "PetscInitialize");
    check(PetscPushErrorHandler(PetscReturnErrorHandler, nullptr), "PetscPushErrorHandler");
  }
  ~Runtime() { PetscFinalize(); }
};
}  // namespace

void ensure_initialized() {
  Runtime::ensure();
}

}  // namespace petsc
#endif

int launched_process_count() {
  // Open MPI, MPICH (Hydra), PMIx launchers.
  for (const char* variable : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
    if (const char* value = std::getenv(variable)) {
      const int n = std::atoi(value);
      if (n > 0) return n;
    }
  return 1;
}

void start_processes() {
  const int launched = launched_process_count();
  if (launched <= 1) return;
#if MORTISE_HAVE_PETSC
  petsc::ensure_initialized();
  PetscMPIInt r = 0, n = 1;
  petsc::check(MPI_Comm_rank(PETSC_COMM_WORLD, &r), "MPI_Comm_rank");
  petsc::check(MPI_Comm_size(PETSC_COMM_WORLD, &n), "MPI_Comm_size");
  rank = r;
  count = n;
#else
  throw Error(fmt::format(
      "mortise was started as {} MPI processes, but this build has no PETSc (and so no MPI): "
      "run it as one process, or rebuild with libpetsc-real-dev installed",
      launched));
#endif
}

int process_rank() {
  return rank;
}

int process_count() {
  return count;
}

void barrier() {
  if (count <= 1) return;
#if MORTISE_HAVE_PETSC
  petsc::check(MPI_Barrier(PETSC_COMM_WORLD), "MPI_Barrier");
#endif
}

bool any_process(bool flag) {
  if (count <= 1) return flag;
#if MORTISE_HAVE_PETSC
  int local = flag ? 1 : 0, global = 0;
  petsc::check(MPI_Allreduce(&local, &global, 1, MPI_INT, MPI_MAX, PETSC_COMM_WORLD),
               "MPI_Allreduce");
  return global != 0;
#else
  return flag;
#endif
}

void broadcast(std::vector<int>& values) {
  if (count <= 1 || values.size() > static_cast<std::size_t>(INT32_MAX)) return;
#if MORTISE_HAVE_PETSC
  long long size = static_cast<long long>(values.size());
  petsc::check(MPI_Bcast(&size, 1, MPI_LONG_LONG, 0, PETSC_COMM_WORLD), "MPI_Bcast");
  values.resize(static_cast<std::size_t>(size));
  if (size > 0)
    petsc::check(MPI_Bcast(values.data(), static_cast<int>(size), MPI_INT, 0, PETSC_COMM_WORLD),
                 "MPI_Bcast");
#endif
}

void sum_over_processes(std::span<double> values) {
  if (count <= 1 || values.empty()) return;
#if MORTISE_HAVE_PETSC
  petsc::check(MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()),
                             MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD),
               "MPI_Allreduce");
#endif
}

std::vector<std::byte> gather_to_all(const void* local, std::size_t n_elements,
                                     std::size_t element_size) {
  const std::byte* bytes = static_cast<const std::byte*>(local);
  if (count <= 1) return std::vector<std::byte>(bytes, bytes + n_elements * element_size);
#if MORTISE_HAVE_PETSC
  // Counted in elements (an MPI type of element_size bytes), so that a process's share may
  // exceed 2^31 bytes.
  MORTISE_CHECK(n_elements <= static_cast<std::size_t>(INT32_MAX) &&
                    element_size <= static_cast<std::size_t>(INT32_MAX),
                "internal error: {} elements of {} bytes are too many to gather", n_elements,
                element_size);
  const int n = count;
  const int mine = static_cast<int>(n_elements);
  std::vector<int> counts(static_cast<std::size_t>(n)), offsets(static_cast<std::size_t>(n), 0);
  petsc::check(MPI_Allgather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, PETSC_COMM_WORLD),
               "MPI_Allgather");
  long long total = 0;
  for (int p = 0; p < n; ++p) {
    MORTISE_CHECK(total <= INT32_MAX, "internal error: too many elements to gather ({})", total);
    offsets[static_cast<std::size_t>(p)] = static_cast<int>(total);
    total += counts[static_cast<std::size_t>(p)];
  }
  MORTISE_CHECK(total <= INT32_MAX, "internal error: too many elements to gather ({})", total);
  std::vector<std::byte> all(static_cast<std::size_t>(total) * element_size);
  MPI_Datatype element;
  petsc::check(MPI_Type_contiguous(static_cast<int>(element_size), MPI_BYTE, &element),
               "MPI_Type_contiguous");
  petsc::check(MPI_Type_commit(&element), "MPI_Type_commit");
  const int code = MPI_Allgatherv(local, mine, element, all.data(), counts.data(), offsets.data(),
                                  element, PETSC_COMM_WORLD);
  MPI_Type_free(&element);
  petsc::check(code, "MPI_Allgatherv");
  return all;
#else
  return std::vector<std::byte>(bytes, bytes + n_elements * element_size);
#endif
}

std::optional<std::string> first_error(const std::optional<std::string>& local) {
  if (count <= 1) return local;
#if MORTISE_HAVE_PETSC
  int mine = local ? rank : count, first = count;
  petsc::check(MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, PETSC_COMM_WORLD),
               "MPI_Allreduce");
  if (first == count) return std::nullopt;
  long long size = rank == first ? static_cast<long long>(local->size()) : 0;
  petsc::check(MPI_Bcast(&size, 1, MPI_LONG_LONG, first, PETSC_COMM_WORLD), "MPI_Bcast");
  std::string message = rank == first ? *local : std::string(static_cast<std::size_t>(size), ' ');
  if (size > 0)
    petsc::check(
        MPI_Bcast(message.data(), static_cast<int>(size), MPI_CHAR, first, PETSC_COMM_WORLD),
        "MPI_Bcast");
  return message;
#else
  return local;
#endif
}

}  // namespace mortise::solver
