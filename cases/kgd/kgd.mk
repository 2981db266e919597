# Shared targets of cases/kgd and cases/kgd-toughness (their Makefiles set REGIME, AFTER and FULL_AFTER).
#   make               = check: scene.toml on the CPU (what CI runs)
#   make full          full.toml on the GPU (BACKEND=cpu to run it here)
#   make convergence   scene.toml at three element sizes along the path: out/convergence.csv (error, time)
#   make figures       the check, then out/NAME.png (copied to docs/img/)
#   make clean
# BIN=DIR runs the tools from DIR (default ROOT/build/bin); THREADS=N sets the solver's threads;
# RESULTS=FILE checks results made elsewhere (e.g. on a GPU) against SCENE (default scene.toml).
HERE := $(CURDIR)
ROOT := $(abspath $(HERE)/../..)
PY ?= /usr/bin/python3
BIN ?= $(ROOT)/build/bin
THREADS ?=
BACKEND ?= cuda
RESULTS ?=
SCENE ?= scene.toml
SIZES ?= 0.1,0.05,0.025
RUN = $(PY) $(ROOT)/cases/kgd/run.py --case $(HERE) --regime $(REGIME) --bin "$(BIN)" --threads "$(THREADS)"

.PHONY: all check smoke full convergence figures build clean

all: check

include $(ROOT)/cases/build.mk

check: build
	$(RUN) --after $(AFTER) --scene $(SCENE) $(if $(RESULTS),--results $(RESULTS))

smoke: check

full: build
	$(RUN) --after $(FULL_AFTER) --scene full.toml --backend $(BACKEND) $(if $(RESULTS),--results $(RESULTS))

convergence: build
	$(RUN) --after $(AFTER) --scene scene.toml --sizes $(SIZES)

figures: build
	$(RUN) --after $(AFTER) --scene $(SCENE) --figures $(if $(RESULTS),--results $(RESULTS))

clean:
	rm -rf $(HERE)/out
