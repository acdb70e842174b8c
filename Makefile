# The two README commands: `make demo` and `make test`. Each installs missing Debian packages
# (scripts/install-deps.sh), configures, builds, then runs the main job / every test.
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
CARBENCH = $(BUILD_DIR)/src/app/carbench

.PHONY: all deps configure build demo test gate-full sanitize bench clean

all: build

# make test also installs Slurm and munge (the Slurm test); make demo does not need them.
DEPS_FLAGS ?=
test: DEPS_FLAGS = --slurm

deps:
	@bash scripts/install-deps.sh $(DEPS_FLAGS)

configure: deps
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) $(CMAKE_FLAGS)

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

# The main job on the built-in defaults: every shipped scenario in closed loop, scored, with a
# table at the end (results in results/standard/).
demo: build
	$(CARBENCH) run scenarios/suites/standard.json

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

# The full gate tier: the league, 40 BARN worlds, 100 corridors and the SLAM / AMCL / navigation
# scenarios at full length, each against its baseline in results/baselines/ (docs/gating.md).
gate-full: build
	bash scripts/gate-full.sh --build $(BUILD_DIR)

# The same tests under AddressSanitizer + UndefinedBehaviorSanitizer, in their own build folder.
sanitize:
	LSAN_OPTIONS=suppressions=$(CURDIR)/scripts/lsan.supp $(MAKE) test BUILD_DIR=build-asan BUILD_TYPE=RelWithDebInfo CMAKE_FLAGS="-DCARBENCH_SANITIZE=ON -DCARBENCH_BUILD_BENCHMARKS=OFF"

# Both benchmark programs, merged into results/bench/bench.{json,md,html}.
bench: build
	$(CARBENCH) bench --out results/bench

clean:
	rm -rf build build-asan
