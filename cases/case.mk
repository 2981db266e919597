# Shared targets of a case folder (cases/NAME/Makefile sets MESH_SIZES and SMOKE_SIZES, then includes this).
#   make            = check: mesh, solve and post at every size, then the reference check
#   make smoke      coarse sizes only, feature checks (what CI runs)
#   make figures    line plot of all sizes and the pressure map (needs `make deps-render`)
#   make clean
ROOT := $(abspath $(dir $(lastword $(MAKEFILE_LIST)))/..)
PY ?= /usr/bin/python3
BACKEND ?= cpu
THREADS ?=
RUN = $(PY) $(ROOT)/cases/run_case.py --case . --backend $(BACKEND) --threads "$(THREADS)"

.PHONY: all check smoke figures build clean

all: check

include $(ROOT)/cases/build.mk

check: build
	$(RUN) --sizes $(MESH_SIZES)

smoke: build
	$(RUN) --sizes $(SMOKE_SIZES) --smoke

figures: build
	$(RUN) --sizes $(MESH_SIZES) --figures

clean:
	rm -rf out
