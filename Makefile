# dnf4d: the user's entry point. `make help` lists the targets.
SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c
.DELETE_ON_ERROR:
.SUFFIXES:
MAKEFLAGS += --warn-undefined-variables --no-builtin-rules

BUILD ?= build
JOBS ?= $(shell nproc)
BIN := $(BUILD)/bin
CMAKE_FLAGS ?=
PLAN_FLAGS ?=
# TORCH_DIR: a libtorch's CMake folder (e.g. `python3 -c 'import torch; print(torch.utils.cmake_prefix_path)'`/Torch,
# or an official CUDA libtorch's share/cmake/Torch); empty = Debian's libtorch.
TORCH_DIR ?=
ifneq ($(strip $(TORCH_DIR)),)
CMAKE_FLAGS += -DTorch_DIR=$(TORCH_DIR)
endif

# Debian 12 packages the build, the tests and the demo need. chromium and blender: the report
# page's tests open it and import the .glb files. npm (with Debian's Node.js) only where no npm is
# installed: a Node.js from elsewhere (NodeSource) brings its own and conflicts with Debian's.
DEB_PACKAGES := cmake g++ make ninja-build pkg-config ccache libtorch-dev libgloo-dev libopenblas0-pthread \
  libgoogle-perftools-dev libopenvdb-dev libblosc-dev zlib1g-dev libboost-iostreams-dev python3-imath \
  libopenexr-dev libcgal-dev libeigen3-dev libhdf5-dev libcli11-dev nlohmann-json3-dev libtbb-dev bats \
  libgtest-dev libassimp-dev assimp-testmodels chromium blender clang-15 libfuzzer-15-dev $(if $(shell command -v npm),,npm)
# npm modules (web/package-lock.json): three.js and esbuild for the report viewer, the glTF
# validator and playwright-core (drives Debian's chromium; it downloads no browser) for its tests.
WEB_MODULES := web/node_modules/.package-lock.json

.DEFAULT_GOAL := help
.PHONY: help deps build test unit cli-test bench plan fuzz clean

help: ## List the targets
	@echo "dnf4d: dictionary-based neural fields for 4D generation"
	@echo
	@grep -hE '^[a-zA-Z_-]+:.*## ' $(MAKEFILE_LIST) | sed -E 's/:.*## /\t/' | awk -F'\t' '{printf "  make %-10s %s\n", $$1, $$2}'
	@echo
	@echo "Variables: BUILD=$(BUILD) JOBS=$(JOBS) DATA OUT PRESET SAMPLES FRAMES (see docs/pipeline.md)"

deps: ## Install the Debian packages and npm modules (web/node_modules) that are missing
	@missing=""; \
	for p in $(DEB_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' "$$p" 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "deps: installing$$missing"; \
	  sudo=""; [ "$$(id -u)" = 0 ] || sudo=sudo; \
	  $$sudo apt-get update -qq; \
	  DEBIAN_FRONTEND=noninteractive $$sudo apt-get install -y -qq --no-install-recommends $$missing; \
	fi
	@if [ ! -f $(WEB_MODULES) ] || [ web/package-lock.json -nt $(WEB_MODULES) ]; then \
	  echo "deps: installing the npm modules of web/package-lock.json into web/node_modules"; \
	  (cd web && npm ci --no-audit --no-fund --loglevel=error); \
	fi

$(BUILD)/build.ninja: CMakeLists.txt | deps
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

build: deps $(BUILD)/build.ninja ## Release build; programs land in build/bin/
	cmake --build $(BUILD) -j $(JOBS)

test: build ## Build, then run the unit tests (ctest) and the Bats tests of the programs
	@tests/run-tests.sh $(BUILD)

bench: build ## Run the benchmarks; JSON in build/bench/*.json
	@tests/run-bench.sh $(BUILD)

plan: build ## What PRESET's training costs per stage, here and on GPU (plan --help)
	@$(BIN)/plan $(PRESET) $(PLAN_FLAGS)

# Fuzzing (tests/fuzz/): FUZZ_S seconds per target (0 = only the corpus, the regression check),
# FUZZ_TARGETS a subset (anime obj ply ...; empty = all), FUZZ_JOBS workers per target.
FUZZ_S ?= 60
FUZZ_TARGETS ?=
FUZZ_JOBS ?= 1
fuzz: deps ## Fuzz every file reader FUZZ_S s each (clang, ASan+UBSan); report in BUILD/fuzz/fuzz-report.json
	@FUZZ_JOBS=$(FUZZ_JOBS) tests/fuzz/run-fuzz.sh $(BUILD)/fuzz $(FUZZ_S) $(FUZZ_TARGETS)

clean: ## Remove the build folder
	rm -rf $(BUILD)

-include pipelines/dnf.mk
