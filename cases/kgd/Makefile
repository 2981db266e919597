# kgd: a viscosity-dominated plane-strain hydraulic fracture against the M-vertex (see README.md).
#   make            = check: scene.toml, 1 s, on the CPU (what CI runs)
#   make full       full.toml, 10 s, on the GPU (BACKEND=cpu to run it here: about 40 min)
#   make figures    the check, then out/kgd.png (copied to docs/img/)
#   make clean
# BIN=DIR runs the tools from DIR (default ROOT/build/bin); THREADS=N sets the solver's threads;
# RESULTS=FILE checks results made elsewhere (e.g. on a GPU) against the scene given by SCENE.
ROOT := $(abspath $(dir $(lastword $(MAKEFILE_LIST)))/../..)
HERE := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
PY ?= /usr/bin/python3
BIN ?= $(ROOT)/build/bin
THREADS ?=
BACKEND ?= cuda
RESULTS ?=
SCENE ?= scene.toml
AFTER ?= 0.2
RUN = $(PY) $(ROOT)/cases/kgd/run.py --case $(HERE) --regime $(REGIME) --after $(AFTER) --bin "$(BIN)" --threads "$(THREADS)"
REGIME ?= M

.PHONY: all check smoke full figures build clean

all: check

# SKIP_BUILD=1: the caller (CTest) has built the tools already.
build:
ifndef SKIP_BUILD
	@$(MAKE) -s -C $(ROOT) build >/dev/null
endif

check: build
	$(RUN) --scene $(SCENE) $(if $(RESULTS),--results $(RESULTS))

smoke: check

full: build
	$(RUN) --scene full.toml --backend $(BACKEND) $(if $(RESULTS),--results $(RESULTS))

figures: build
	$(RUN) --scene $(SCENE) --figures $(if $(RESULTS),--results $(RESULTS))

clean:
	rm -rf $(HERE)/out
