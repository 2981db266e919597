# terzaghi: 1D consolidation of a poroelastic column against eq 30-31 (see README.md).
#   make            = check at mesh 0.5 m (what CI runs)
#   make full       the check at mesh 0.25 m
#   make figures    the check, then out/terzaghi.png (copied to docs/img/)
#   make clean
# BIN=DIR runs the tools from DIR (default ROOT/build/bin); THREADS=N sets the solver's threads.
ROOT := $(abspath $(dir $(lastword $(MAKEFILE_LIST)))/../..)
HERE := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
PY ?= /usr/bin/python3
BIN ?= $(ROOT)/build/bin
THREADS ?=
RUN = $(PY) $(HERE)/run.py --bin "$(BIN)" --threads "$(THREADS)"

.PHONY: all check smoke full figures build clean

all: check

include $(ROOT)/cases/build.mk

check: build
	$(RUN) --size 0.5

smoke: check

full: build
	$(RUN) --size 0.25

figures: build
	$(RUN) --size 0.25 --figures

clean:
	rm -rf $(HERE)/out
