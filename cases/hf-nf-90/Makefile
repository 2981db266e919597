# hf-nf-90: a hydraulic fracture meets two natural fractures at 90 deg (README.md).
# Targets and variables: ../hfnf/hfnf.mk.
EXPECT := crossed
include $(dir $(lastword $(MAKEFILE_LIST)))../hfnf/hfnf.mk
