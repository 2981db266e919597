# hfdem: thin wrapper over CMake. `make test` and `make demo` install what they need first.
BUILD ?= build
CMAKE_ARGS ?=
JOBS ?= $(shell nproc)
DEMO_CASE := cases/seepage-impervious-1

comma := ,
.PHONY: all build deps deps-render test sanitize fuzz bench stability accuracy demo cases clean format help
.PHONY: install

all: build

help:
	@echo "make          build build/bin/hfdem-{mesh,solve,post}"
	@echo "make test     install missing packages, build, run the test suite and a 10 s fuzz run per target"
	@echo "make demo     run the default scene end to end (pictures and tables in $(DEMO_CASE)/out)"
	@echo "make cases    run every case with its check"
	@echo "make sanitize unit and module tests under ASan + UBSan (build-asan/, CPU only)"
	@echo "make fuzz     libFuzzer on the scene reader and model validation (build-fuzz/, clang)"
	@echo "make bench    pore-flow and mechanics step throughput, implicit fracture solve, the coupled KGD step (CPU; BACKEND=cuda adds the GPU) into build/bench-*.md"
	@echo "make stability  the hard-physics stability suite (every scene; CI runs a subset) into build/stability/"
	@echo "make accuracy error against wall time per case and knob -> docs/accuracy.md (QUICK=1: two cases, build/accuracy/)"
	@echo "make install  PREFIX=P: the tools into P/bin, scripts into P/share/hfdem, docs into P/share/doc/hfdem"
	@echo "make sweep    one run per row of PARAMS=table.csv from SCENE=scene.toml (Snakemake), summary in OUT= (docs/studies.md)"
	@echo "make sweep-slurm  the same rows as Slurm jobs (snakemake --slurm); sweep-array: sbatch --array, no Snakemake"
	@echo "make clean    remove build/ and case outputs"

deps:
	@scripts/install-deps.sh

deps-render:
	@scripts/install-deps.sh --render

$(BUILD)/build.ninja:
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_ARGS)

build: $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS)

# The three tools, pvpython scripts and docs into PREFIX (bin/, share/hfdem/, share/doc/hfdem/; docs/install.md).
install: $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS) --target hfdem-mesh hfdem-solve hfdem-post
	cmake --install $(BUILD) $(if $(PREFIX),--prefix $(PREFIX))

test: deps
	$(MAKE) build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)
	$(MAKE) fuzz FUZZ_SECONDS=$(TEST_FUZZ_SECONDS)

# ASan + UBSan build of the unit and module tests (CI runs it after `make test`).
# The damped cantilever runs the same kernels as the shorter mechanics tests for a minute: not under ASan.
SANITIZE_SKIP ?= DampedCantilever
sanitize: deps
	cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHFDEM_SANITIZE=ON -DHFDEM_ENABLE_CUDA=OFF
	cmake --build build-asan -j $(JOBS)
	cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
	  ctest --output-on-failure -j $(JOBS) -L "unit|module" -E "$(SANITIZE_SKIP)"

# libFuzzer on the scene reader and on model validation, briefly (FUZZ_SECONDS each).
FUZZ_SECONDS ?= 30
TEST_FUZZ_SECONDS ?= 10
fuzz: deps
	CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHFDEM_FUZZ=ON \
	  -DHFDEM_ENABLE_CUDA=OFF
	cmake --build build-fuzz -j $(JOBS) --target fuzz_scene fuzz_model
	mkdir -p build-fuzz/corpus-scene build-fuzz/corpus-model
	for d in cases/*/; do cp $$d/scene.toml build-fuzz/corpus-scene/$$(basename $$d).toml; done
	build-fuzz/bin/fuzz_scene -max_total_time=$(FUZZ_SECONDS) -print_final_stats=1 build-fuzz/corpus-scene
	build-fuzz/bin/fuzz_model -max_total_time=$(FUZZ_SECONDS) -print_final_stats=1 build-fuzz/corpus-model

bench: build
	$(BUILD)/bin/hfdem-bench-pore --threads 1 > $(BUILD)/bench-pore.md
	$(BUILD)/bin/hfdem-bench-pore --threads 2 | tail -n +3 >> $(BUILD)/bench-pore.md
	@cat $(BUILD)/bench-pore.md
	echo "Intact joints implicit (the default):" > $(BUILD)/bench-mech.md
	$(BUILD)/bin/hfdem-bench-mech --threads 1 >> $(BUILD)/bench-mech.md
	$(BUILD)/bin/hfdem-bench-mech --threads 2 | tail -n +3 >> $(BUILD)/bench-mech.md
	printf '\nIntact joints explicit (mechanics.intact_joints = "explicit"):\n' >> $(BUILD)/bench-mech.md
	$(BUILD)/bin/hfdem-bench-mech --threads 2 --intact explicit >> $(BUILD)/bench-mech.md
	@cat $(BUILD)/bench-mech.md
	$(BUILD)/bin/hfdem-bench-fracture --dormant 17000 > $(BUILD)/bench-fracture.md
	@cat $(BUILD)/bench-fracture.md
	/usr/bin/python3 tests/bench/bench_coupled.py --bin $(BUILD)/bin $(if $(filter-out cpu,$(BACKEND)),--backend cpu$(comma)$(BACKEND)) > $(BUILD)/bench-coupled.md
	@cat $(BUILD)/bench-coupled.md

# What accuracy costs in time: every case's sweep.toml -> docs/accuracy.md (QUICK=1: the machinery on two
# cases, page under build/accuracy/). THREADS=N, BACKEND=cuda, CASES=a,b.
accuracy: build
	/usr/bin/python3 cases/accuracy.py --out $(BUILD)/accuracy $(if $(QUICK),--quick) $(if $(THREADS),--threads $(THREADS)) \
	  $(if $(BACKEND),--backend $(BACKEND)) $(if $(CASES),--cases $(CASES))

# Hard-physics scenes at real parameters: each completes or stops naming where and when (tests/stability).
stability: build
	/usr/bin/python3 tests/stability/run.py --bin $(BUILD)/bin --out $(BUILD)/stability

demo: deps-render
	$(MAKE) build
	$(MAKE) -C $(DEMO_CASE) all figures
	@echo
	@echo "demo: pictures and tables are in $(DEMO_CASE)/out/:"
	@ls $(DEMO_CASE)/out/*.png $(DEMO_CASE)/out/*.csv | sed 's/^/  /'

# Every case's check; a failing one does not stop the others, and the failures are listed at the end.
cases: build
	@failed=""; for d in cases/*/; do [ -f $$d/Makefile ] || continue; \
	  $(MAKE) -C $$d all || failed="$$failed $$(basename $$d)"; done; \
	  if [ -n "$$failed" ]; then echo "make cases: failed:$$failed" >&2; exit 1; fi

# Parameter sweeps (docs/studies.md): one run per row of PARAMS (a CSV of scene keys) from SCENE, with
# Snakemake, into OUT/rows/ID/; OUT/summary.csv and summary.png. STUDY=DIR: DIR/params.csv, DIR/scene.toml.
# MEASURES=study.toml (default: beside PARAMS), BACKEND, THREADS (per row), SWEEP_JOBS (rows at once); Slurm: RUNTIME (min),
# SIGNAL (s before the limit), RETRIES, PARTITION, ACCOUNT. SKIP_BUILD=1: the tools are built already.
STUDY ?= studies/fracture-block
PARAMS ?= $(STUDY)/params.csv
SCENE ?= $(STUDY)/scene.toml
SWEEP_NAME ?= $(notdir $(patsubst %/,%,$(dir $(abspath $(PARAMS)))))
OUT ?= $(BUILD)/sweep/$(SWEEP_NAME)
SWEEP_ARGS = --params $(PARAMS) --scene $(SCENE) --out $(OUT) --bin $(BUILD)/bin $(if $(MEASURES),--study $(MEASURES)) \
  $(if $(BACKEND),--backend $(BACKEND)) $(if $(THREADS),--threads $(THREADS)) $(if $(SWEEP_JOBS),--jobs $(SWEEP_JOBS))
SWEEP_SLURM_ARGS = $(if $(RUNTIME),--runtime $(RUNTIME)) $(if $(SIGNAL),--signal-s $(SIGNAL)) \
  $(if $(PARTITION),--partition $(PARTITION)) $(if $(ACCOUNT),--account $(ACCOUNT))
.PHONY: sweep sweep-slurm sweep-array sweep-gather
sweep: $(if $(SKIP_BUILD),,build)
	/usr/bin/python3 studies/sweep.py run $(SWEEP_ARGS)
sweep-slurm: $(if $(SKIP_BUILD),,build)
	/usr/bin/python3 studies/sweep.py run --slurm $(SWEEP_ARGS) $(SWEEP_SLURM_ARGS) $(if $(RETRIES),--retries $(RETRIES))
sweep-array: $(if $(SKIP_BUILD),,build)
	/usr/bin/python3 studies/sweep.py array $(SWEEP_ARGS) $(SWEEP_SLURM_ARGS) $(if $(WAIT),--wait)
sweep-gather:
	/usr/bin/python3 studies/sweep.py gather --out $(OUT)

format:
	clang-format -i $$(git ls-files '*.cpp' '*.hpp' '*.cu')

clean:
	rm -rf $(BUILD) build-asan build-fuzz
	@for d in cases/*/; do rm -rf $$d/out; done
