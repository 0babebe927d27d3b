# Thin wrapper over CMake: `make demo` and `make test` work on a fresh Debian 12 machine.
BUILD_DIR ?= build
JOBS      ?= $(shell nproc)
CMAKE_ARGS ?=
ifeq ($(CI),true)
  CMAKE_ARGS += -DBODYSPACE_WERROR=ON
endif

.PHONY: all deps configure build test test-baseline demo bench bench-true-arms cli-doc regress regress-quick regress-update docs \
        sweep clean format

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

format:
	@git ls-files '*.h' '*.cc' | xargs clang-format -i

clean:
	rm -rf $(BUILD_DIR)
