# Thin wrapper over CMake: `make demo` and `make test` work on a fresh Debian 12 machine.
BUILD_DIR ?= build
JOBS      ?= $(shell nproc)
CMAKE_ARGS ?=
ifeq ($(CI),true)
  CMAKE_ARGS += -DBODYSPACE_WERROR=ON
endif

.PHONY: all deps configure build test test-baseline demo bench bench-true-arms cli-doc regress regress-quick regress-update docs \
        sweep clean format fuzz test-sanitize test-tsan

all: build

deps:
	@.ci/install-deps debian-packages.txt

configure: deps
	@mkdir -p $(BUILD_DIR)
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release $(CMAKE_ARGS) > $(BUILD_DIR)/configure.log 2>&1 \
	  || { cat $(BUILD_DIR)/configure.log; exit 1; }
	@echo "configure: ok ($(BUILD_DIR))"

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS) --timeout 600

# The portable build in its own tree: both ISA worlds at baseline x86-64 (-DBODYSPACE_NATIVE=OFF,
# binaries for another machine) and Eigen's own kernels instead of OpenBLAS
# (-DBODYSPACE_OPENBLAS=OFF), then the whole suite. BASELINE_TARGETS="<targets>" builds only
# those (say bodyspace_learn_tests) and runs the tests they hold; CI runs such a subset
# (.ci/run says which and why).
BASELINE_DIR     ?= build-baseline
BASELINE_TARGETS ?=
test-baseline: deps
	@$(MAKE) --no-print-directory configure BUILD_DIR=$(BASELINE_DIR) \
	  CMAKE_ARGS="$(CMAKE_ARGS) -DBODYSPACE_NATIVE=OFF -DBODYSPACE_OPENBLAS=OFF"
	@cmake --build $(BASELINE_DIR) -j $(JOBS) $(if $(BASELINE_TARGETS),--target $(BASELINE_TARGETS))
	@cd $(BASELINE_DIR) && ctest --output-on-failure -j $(JOBS) --timeout 600 \
	  $(if $(BASELINE_TARGETS),-E '_NOT_BUILT|^Docs[.]')

demo: build
	@.ci/demo $(BUILD_DIR) demo_out

bench: build
	@cmake --build $(BUILD_DIR) -j $(JOBS) --target benchmarks
	@.ci/bench $(BUILD_DIR) bench_out

# The planners on seeded uncalibrated true arms (issue 20): CELLS cells x SEEDS layouts per kind,
# true and detected scenes; hours at the defaults (5 x 50), minutes at CELLS=1 SEEDS=4.
CELLS ?= 5
SEEDS ?= 50
bench-true-arms: build
	@.ci/bench-true-arms $(BUILD_DIR) bench_true_arms $(CELLS) $(SEEDS)

cli-doc: build
	@.ci/cli-doc $(BUILD_DIR) --write notebooks_docs/cli.md

# The pinned pipeline against the baselines in tests/regress/ (bodyspace regress). `make
# regress` runs the full profile, CI the quick one; after an intended change (a planner or
# training change that moves metrics or program digests) `make regress-update` rewrites both
# baselines from this tree, keeping the tolerances of the entries that stay.
REGRESS = $(BUILD_DIR)/bin/bodyspace regress
regress: build
	@$(REGRESS) --profile full --baseline tests/regress/full.json --work $(BUILD_DIR)/regress-full

regress-quick: build
	@$(REGRESS) --profile quick --baseline tests/regress/quick.json --work $(BUILD_DIR)/regress-quick

regress-update: build
	@$(REGRESS) --profile quick --baseline tests/regress/quick.json --work $(BUILD_DIR)/regress-quick --update
	@$(REGRESS) --profile full --baseline tests/regress/full.json --work $(BUILD_DIR)/regress-full --update

# The notebooks of notebooks_docs/ executed headless with Debian's interpreter on the outputs of
# a small pipeline (.ci/docs); fails when a notebook fails. Output: docs_out/.
docs: build
	@.ci/docs $(BUILD_DIR) docs_out

# The pipeline as a Snakemake workflow (workflow/Snakefile, parameters in workflow/config.yaml)
# on this machine: every arm babbled and trained, every layout rendered, perceived, planned and
# simulated, the bench in shards and merged, the regression, all artifacts in sweep_out/store.
# Reruns only what changed or did not finish. SWEEP_ARGS go to snakemake (say "-n" to see the
# plan, "--config work=DIR bodyspace=OTHER_BUILD/bin/bodyspace", or a target such as
# "sweep_out/bench/merged"). On a cluster run snakemake with a profile instead (README).
SWEEP_CORES ?= 2
SWEEP_ARGS  ?=
sweep: build
	@/usr/bin/python3 -m snakemake -s workflow/Snakefile --cores $(SWEEP_CORES) --rerun-incomplete --keep-going \
	  $(SWEEP_ARGS)

# Fuzzing and sanitizers (README "Fuzzing and sanitizers"), each in a build directory of its own.
# `make fuzz` builds the libFuzzer targets of tests/fuzz with clang (ASan + UBSan) and runs each
# for FUZZ_SECONDS or FUZZ_RUNS executions, whichever comes first, FUZZ_JOBS targets at a time
# (FUZZ_TARGETS: a regex over their names); the numbers land in
# $(FUZZ_DIR)/fuzz-summary.{md,json}. `make test-sanitize` builds SANITIZE_BUILD and runs the
# tests of the folders in SANITIZE_LABELS (a ctest label regex; default every folder) under
# ASan + UBSan; `make test-tsan` runs TSAN_TESTS (a test name regex) under TSan.
FUZZ_DIR      ?= build-fuzz
FUZZ_SECONDS  ?= 60
FUZZ_TARGETS  ?= .
FUZZ_RUNS     ?= 10000000
FUZZ_JOBS     ?= 1
ASAN_DIR      ?= build-asan
TSAN_DIR      ?= build-tsan
SAN_CXX       ?= clang++-14
SAN_CC        ?= clang-14
SANITIZE_BUILD ?= all
SANITIZE_LABELS ?= .
# A ctest name regex of tests to leave out of test-sanitize (CI leaves out hw/'s slowest).
SANITIZE_EXCLUDE ?=
# The threaded parts: learn/'s LM kernels (OpenMP), the artifact store, the arm drivers. TSan
# learns OpenMP's synchronisation from LLVM's Archer tool (libarcher, OMP_TOOL_LIBRARIES);
# OpenBLAS is left out (its threads are libgomp's, which TSan cannot see into).
TSAN_TESTS    ?= ^(LmSolver|LmDamping|Mlp|MlpShape|DenseKernels|BodyTraining|ArtifactStore|SimpleMessageDriverTest|SimulatedArmDriverTest|DriverBabbler)\.
TSAN_BUILD    ?= bodyspace_learn_tests bodyspace_io_tests bodyspace_hw_tests bodyspace_datasets_tests
ARCHER        ?= /usr/lib/llvm-14/lib/libarcher.so
SAN_CMAKE = -DCMAKE_C_COMPILER=$(SAN_CC) -DCMAKE_CXX_COMPILER=$(SAN_CXX) \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" -DBODYSPACE_BUILD_BENCHMARKS=OFF -DBODYSPACE_THREEJS=OFF
SAN_ENV = BODYSPACE_QUIET=1 ASAN_OPTIONS=detect_leaks=1 \
  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitize/lsan.supp:print_suppressions=0 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  TSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitize/tsan.supp:halt_on_error=1:second_deadlock_stack=1:ignore_noninstrumented_modules=1 \
  OMP_TOOL_LIBRARIES=$(ARCHER)

fuzz:
	@command -v $(SAN_CXX) > /dev/null || { echo "fuzz: $(SAN_CXX) not found (apt-get install clang-14 libclang-rt-14-dev)"; exit 1; }
	@mkdir -p $(FUZZ_DIR)
	@cmake -S . -B $(FUZZ_DIR) $(SAN_CMAKE) -DBODYSPACE_FUZZ=ON -DBODYSPACE_BUILD_TESTS=OFF \
	  > $(FUZZ_DIR)/configure.log 2>&1 || { cat $(FUZZ_DIR)/configure.log; exit 1; }
	@cmake --build $(FUZZ_DIR) -j $(JOBS) --target fuzz_targets
	@tests/fuzz/run $(FUZZ_DIR) $(FUZZ_SECONDS) '$(FUZZ_TARGETS)' --runs $(FUZZ_RUNS) --jobs $(FUZZ_JOBS)

test-sanitize:
	@mkdir -p $(ASAN_DIR)
	@cmake -S . -B $(ASAN_DIR) $(SAN_CMAKE) -DBODYSPACE_SANITIZE=address -DBODYSPACE_BUILD_TESTS=ON \
	  > $(ASAN_DIR)/configure.log 2>&1 || { cat $(ASAN_DIR)/configure.log; exit 1; }
	@cmake --build $(ASAN_DIR) -j $(JOBS) --target $(SANITIZE_BUILD)
	@cd $(ASAN_DIR) && $(SAN_ENV) ctest --output-on-failure -j $(JOBS) --timeout 1800 -L '$(SANITIZE_LABELS)' \
	  $(if $(SANITIZE_EXCLUDE),-E '$(SANITIZE_EXCLUDE)')

test-tsan:
	@mkdir -p $(TSAN_DIR)
	@cmake -S . -B $(TSAN_DIR) $(SAN_CMAKE) -DBODYSPACE_SANITIZE=thread -DBODYSPACE_OPENBLAS=OFF \
	  > $(TSAN_DIR)/configure.log 2>&1 || { cat $(TSAN_DIR)/configure.log; exit 1; }
	@$(SAN_ENV) cmake --build $(TSAN_DIR) -j $(JOBS) --target $(TSAN_BUILD)
	@cd $(TSAN_DIR) && $(SAN_ENV) ctest --output-on-failure -j $(JOBS) --timeout 1800 -R '$(TSAN_TESTS)'

format:
	@git ls-files '*.h' '*.cc' | xargs clang-format -i

clean:
	rm -rf $(BUILD_DIR)
