# Thin wrapper over CMake: `make demo` and `make test` work on a fresh Debian 12 machine.
BUILD_DIR ?= build
JOBS      ?= $(shell nproc)
CMAKE_ARGS ?=
ifeq ($(CI),true)
  CMAKE_ARGS += -DBODYSPACE_WERROR=ON
endif

.PHONY: all deps configure build test demo bench cli-doc clean format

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

demo: build
	@.ci/demo $(BUILD_DIR) demo_out

bench: build
	@cmake --build $(BUILD_DIR) -j $(JOBS) --target benchmarks
	@echo "benchmarks built in $(BUILD_DIR)/bin (bodyspace-bench-*)"

cli-doc: build
	@.ci/cli-doc $(BUILD_DIR) --write notebooks_docs/cli.md

format:
	@git ls-files '*.h' '*.cc' | xargs clang-format -i

clean:
	rm -rf $(BUILD_DIR)
