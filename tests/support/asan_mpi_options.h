#pragma once
// For test binaries that start Open MPI (through PETSc): include in exactly one source file.
// Open MPI's libraries have no frame pointers: LeakSanitizer's fast unwinder then loses the
// stacks of their never-freed start-up allocations, and no suppression (.ci/lsan.supp) can name
// them. The slow unwinder keeps them (and costs time at every allocation: only in these tests).
#if defined(__SANITIZE_ADDRESS__)
extern "C" const char* __asan_default_options() {
  return "fast_unwind_on_malloc=0";
}
#endif
