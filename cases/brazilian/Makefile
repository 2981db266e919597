# brazilian: Brazilian disc test, split along the loaded diameter (see README.md).
#   make            = check: mesh, solve, post, then the strength and crack checks (what CI runs)
#   make smoke      the same (the case has one size)
#   make figures    the check, then out/load_displacement.png and out/cracks.png (copied to docs/img/)
#   make rates      the check, then the solve again at half and twice the platen speed (out/rates.csv)
#   make clean
# BIN=DIR runs hfdem-mesh and hfdem-solve from DIR (default ROOT/build/bin); THREADS=N sets the solver's threads.
ROOT := $(abspath $(dir $(lastword $(MAKEFILE_LIST)))/../..)
HERE := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
PY ?= /usr/bin/python3
BIN ?= $(ROOT)/build/bin
THREADS ?=
RUN = $(PY) $(HERE)/run.py --bin "$(BIN)" --threads "$(THREADS)"

.PHONY: all check smoke figures rates build clean

all: check

include $(ROOT)/cases/build.mk

check: build
	$(RUN)

smoke: check

figures: build
	$(RUN) --figures

rates: build
	$(RUN) --rates

clean:
	rm -rf $(HERE)/out
