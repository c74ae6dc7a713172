# Thin wrapper over CMake; see README.md.
BUILD_DIR ?= build
BUILD_TYPE ?= RelWithDebInfo
JOBS ?= $(shell nproc)

.PHONY: all deps deps-test configure build demo dashboard test tsan bench bench-security bench-gateway bench-micro bench-layout layout-study faults soak experiments fuzz install package clean format

all: build

deps:
	@deploy/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

demo: build
	@deploy/demo.sh $(BUILD_DIR)

deps-test:
	@deploy/install-deps.sh --test

# The dashboard (gateway and browser app) of whatever rig runs on this machine: RIG=ball by
# default, port 8090, the recordings directory for review.
dashboard: build
	@deploy/dashboard.sh $(BUILD_DIR)

test: deps-test build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS) --timeout 600

# The lock-free hand-overs under ThreadSanitizer alone (they also run in `make test`).
tsan: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -L tsan

# The loop-timing table (figure, same-run baseline, ratio, goal): about 17 minutes.
bench: build
	@bench/loop-bench.sh $(BUILD_DIR)

# What DDS Security costs the loop, per protection of the loop topics: about 4 minutes.
bench-security: build
	@bench/security-bench.sh $(BUILD_DIR)

# The dashboard gateway's CPU at 10 kHz with one headless browser attached: about 1 minute.
bench-gateway: deps-test build
	@bench/gateway-bench.sh $(BUILD_DIR)

# The micro-benchmarks: one plant tick, one controller step, one H-infinity synthesis, one
# layout-objective evaluation, one rig I/O frame exchange.
bench-micro: build
	@for b in plant_tick_bench controller_step_bench dia_synthesis_bench layout_objective_bench; do \
	  echo "== $$b"; $(BUILD_DIR)/bin/$$b --benchmark_min_time=0.2 || exit 1; done
	@echo "== rig_io_roundtrip"; $(BUILD_DIR)/bin/rig_io_roundtrip || exit 1

# Paper 003's magnet-layout GA study (issue 16): 7 weightings x 9 gaps x 10 runs on all cores,
# into $(BUILD_DIR)/layout/: runs.csv, history.csv, summary.md, the SVGs and the best W_Z = 0.5
# layout as a rig (flexible_plate_layout.yaml). About 1-3 minutes on 2 cores.
layout-study: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS) --target maglev-layout
	@$(BUILD_DIR)/bin/maglev-layout study --out $(BUILD_DIR)/layout \
	  --write-rig $(BUILD_DIR)/layout/flexible_plate_layout.yaml

# The layout objective per evaluation (superposed vs direct solve, same run) and the whole
# study's wall time: about 2-4 minutes.
bench-layout: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS) --target maglev-layout layout_objective_bench
	@bench/layout-bench.sh $(BUILD_DIR)

# The fault matrix, long form: every fault x {lockstep, paced} under 2x100 % CPU load,
# SIGKILL cases >= 30 times each (the short form runs in `make test`).
faults: build
	@tests/faults/run.sh $(BUILD_DIR)

# Every paper's experiment (experiments/*.yaml) on real processes in lockstep, reported
# against the papers in build/experiments/ (MAGLEV_EXPERIMENT_MODE=realtime on a machine that can).
experiments: build
	@experiments/run-all.sh $(BUILD_DIR)

# 30 minutes of lockstep levitation with a switch every 10 s: memory slope, lost samples, gaps.
soak: build
	@tests/soak/run.sh $(BUILD_DIR)

# libFuzzer targets (clang, ASan+UBSan) over the config loaders, the MCAP reader and the rig
# frame parser, 10 minutes each, in their own build directory.
fuzz: deps
	@tests/fuzz/run.sh

# The programs, configs and controller SDK into PREFIX (cmake/README.md has the layout).
PREFIX ?= /usr/local
install: build
	@cmake --install $(BUILD_DIR) --prefix $(PREFIX)

# The Debian packages maglev-hil (runtime) and maglev-hil-dev (SDK), into $(BUILD_DIR)
# (README.md, "Lab machines").
package: build
	@cd $(BUILD_DIR) && cpack -G DEB
	@ls $(BUILD_DIR)/maglev-hil*.deb

format:
	@git ls-files '*.h' '*.cpp' | xargs clang-format -i

clean:
	@rm -rf $(BUILD_DIR)
