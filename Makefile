# The two commands of the README:
#   make demo   install what is missing, build, run the flagship example, print where results are
#   make test   install what is missing, build, run the whole test suite (exit code = result)
#   make install PREFIX=DIR   build the program and copy it to DIR/bin/mortise (default /usr/local)
#   make fuzz   build the libFuzzer targets (clang, preset "fuzz") and run each for FUZZ_TIME s
#   make corpus   the generated contact corpus, 200 cases (CORPUS_CASES; `make test` runs 16)
#   make scaling   Mortise against CalculiX on the patch tests (bench/scaling_study.py; installs
#               CalculiX by scripts/setup_bench.sh); SCALING_ARGS=--quick for small sizes only
# CI (CI=true in the environment) builds with -Werror through the "ci" preset.

PRESET ?= $(if $(filter true,$(CI)),ci,release)
BUILD_DIR := build/release
JOBS ?= $(shell nproc)
DEMO ?= examples/meshtying_patch/meshtying_patch_mixed.yaml
DEMO_OUT ?= results/demo
PREFIX ?= /usr/local
FUZZ_TIME ?= 30

.PHONY: all setup configure build test demo install asan tsan fuzz bench corpus scaling mpi-examples format clean

all: build

setup:
	@bash scripts/setup.sh

configure: setup
	@cmake --preset $(PRESET) >/dev/null

build: configure
	@cmake --build --preset $(PRESET) -j $(JOBS)

test: build
	@ctest --preset $(PRESET)

demo: configure
	@cmake --build --preset $(PRESET) -j $(JOBS) --target mortise_app
	@bash scripts/demo.sh "$(DEMO)" "$(DEMO_OUT)"

install: configure
	@cmake --build --preset $(PRESET) -j $(JOBS) --target mortise_app
	@cmake --install $(BUILD_DIR) --prefix "$(PREFIX)"

asan: setup
	@cmake --preset asan >/dev/null
	@cmake --build --preset asan -j $(JOBS)
	@# The numerical studies (mesh-refinement rates, the Newton order, the contact corpus, the
	@# examples compared across formulations and solvers, meshio) are not built here
	@# (MORTISE_NUMERICS_TESTS=OFF): numbers, not memory checks, run by the release suite. Of the
	@# rest, release only: the larger contact examples (contact_patch, hertz, ironing), the
	@# every-example and every-process sweeps, and the finite-difference checks of the contact
	@# linearisation and of the weighted slip on quad8/quad9 (and the slip's on tri6) faces (75-130
	@# s each here; the linear faces walk the same code and run here, with the exact-patch and
	@# sum-rule tests).
	@ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$(CURDIR)/.ci/lsan.supp \
	  UBSAN_OPTIONS=print_stacktrace=1 ctest --preset asan \
	  -E "Example.*(contact_patch|hertz|ironing)|Processes.*(contact_patch|gmsh_uniaxial|uniaxial_|meshtying)|ProcessesDistributedAssembly.AnElementInverted|UnsupportedBody.EveryExampleIsAccepted|OutputFields.ContactSurfaceSeries|ContactSolve.Ironing|(ContactGeometryCase|FeatureCouplingCase)\.(Linearisation|CondensedOperator)MatchesFiniteDifferences/(quad[89]|tri6_quad9)|ContactGeometryCase\.SlipLinearisationMatchesFiniteDifferences/(quad[89]|tri6)"

# ThreadSanitizer on the threaded loops (assembly, stress recovery, sparsity, mesh checks, the
# tie condensation T^T K T, the in-place system sum), with more threads than cores; clang +
# libomp + Archer (the tsan presets).
TSAN_TESTS := tsan_canary problem_solid_model_test problem_stress_strain_test fem_sparsity_test mesh_validate_test \
  contact_contact_evaluation_test solver_petsc_solver_test solver_tie_condensation_test fem_pattern_sum_test
tsan: setup
	@cmake --preset tsan >/dev/null
	@cmake --build --preset tsan -j $(JOBS) --target $(TSAN_TESTS)
	@ctest --preset tsan -R "ThreadSanitizer|SolidModel|Recovery|Sparsity|Validate|ContactGeometryThreads|PetscUnavailable|TieCondensation|PatternSum"

# libFuzzer targets of the readers (docs/reliability.md, "Coverage-guided fuzzing"): FUZZ_TIME
# seconds per target; fails on a crash, a leak, undefined behaviour or an input that takes over 20 s.
fuzz: setup
	@cmake --preset fuzz >/dev/null
	@cmake --build --preset fuzz -j $(JOBS)
	@python3 scripts/fuzz_targets.py --time $(FUZZ_TIME)

# The generated contact corpus (tests/integration/contact_corpus_test.cpp, docs/verification.md):
# CORPUS_CASES random contact problems, each checked against the invariants of every run.
CORPUS_CASES ?= 200
corpus: configure
	@cmake --build --preset $(PRESET) -j $(JOBS) --target integration_contact_corpus_test
	@MORTISE_CORPUS_CASES=$(CORPUS_CASES) $(BUILD_DIR)/tests/integration_contact_corpus_test

bench: build
	@for b in build/release/bench/*_bench; do echo "== $$b"; $$b; done

# Scaling study against CalculiX (docs/performance.md): the full study takes over an hour; it
# rewrites the generated section of docs/performance.md and docs/img/scaling_study.png.
SCALING_ARGS ?=
scaling: configure
	@bash scripts/setup_bench.sh
	@cmake --build --preset $(PRESET) -j $(JOBS) --target mortise_app
	@/usr/bin/python3 bench/scaling_study.py --docs $(SCALING_ARGS)

# Every example with checks on 1, 2 and 3 MPI processes, with its own linear solver and with
# mumps (issue 12; the CI runs a quick subset in tests/integration/processes_test.cpp).
MPI_EXAMPLES_ARGS ?= --linear mumps
mpi-examples: build
	@/usr/bin/python3 scripts/mpi_examples.py $(MPI_EXAMPLES_ARGS)

format:
	@find src apps tests bench fuzz -name '*.h' -o -name '*.cpp' | xargs clang-format -i

clean:
	@rm -rf build results
