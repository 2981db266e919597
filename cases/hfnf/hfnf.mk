# Shared targets of cases/hf-nf-30, -60, -90 and -stress (their Makefiles set EXPECT and, for the
# stress case, STRESS_Y for `full` and CHECK_STRESS_Y for the check), run by cases/hfnf/run.py:
#   make               = check: scene.toml at CHECK_SIZES on the CPU
#   make full          both meshes (h and h/2: FULL_SIZES, h of the scene's last [[mesh.refine]] box),
#                      on the GPU (BACKEND=cpu to run it here)
#   make control       scene.toml without its natural fractures: the crack must run straight along x
#   make figures       out/*.png of the last check or full run (damage, aperture, pressure; matplotlib, and
#                      out/*-pv-{contact,end}.png with ParaView: post/render_cracks.py under pvbatch, where
#                      pvbatch and xvfb-run are found) and out/offsets.png (offset against sigma_x - sigma_y)
#   make movie         out/frames/*.png (matplotlib) and out/frames-pv/*.png (ParaView), one per output of
#                      the finest run, for an animation
#   make clean
# BIN=DIR runs the tools from DIR (default ROOT/build/bin); THREADS=N sets the solver's threads.
HERE := $(CURDIR)
ROOT := $(abspath $(HERE)/../..)
PY ?= /usr/bin/python3
BIN ?= $(ROOT)/build/bin
THREADS ?=
BACKEND ?= cuda
CHECK_SIZES ?= 0.005
FULL_SIZES ?= 0.005,0.0025
STRESS_Y ?=
CHECK_STRESS_Y ?= $(STRESS_Y)
RUN = $(PY) $(ROOT)/cases/hfnf/run.py --case $(HERE) --bin "$(BIN)" --threads "$(THREADS)" --expect $(EXPECT)

.PHONY: all check smoke full control figures movie build clean

all: check

include $(ROOT)/cases/build.mk

check: build
	$(RUN) --sizes $(CHECK_SIZES) --backend cpu $(if $(CHECK_STRESS_Y),--stress-y $(CHECK_STRESS_Y))

smoke: check

full: build
	$(RUN) --sizes $(FULL_SIZES) --backend $(BACKEND) $(if $(STRESS_Y),--stress-y $(STRESS_Y))

control: build
	$(RUN) --sizes $(CHECK_SIZES) --backend cpu --control

figures: build
	$(PY) $(ROOT)/cases/hfnf/figures.py --case $(HERE) --paraview --bin "$(BIN)"
	$(PY) $(ROOT)/cases/hfnf/figures.py --offsets $(HERE)/out/offsets.png --summary $(HERE)/out/summary.csv

movie: build
	$(PY) $(ROOT)/cases/hfnf/figures.py --case $(HERE) --frames
	$(PY) $(ROOT)/cases/hfnf/figures.py --case $(HERE) --frames --paraview --bin "$(BIN)"

clean:
	rm -rf $(HERE)/out
