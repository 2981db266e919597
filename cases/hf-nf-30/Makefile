# hf-nf-30: a hydraulic fracture meets two natural fractures at 30 deg (README.md).
# Targets and variables: ../hfnf/hfnf.mk.
EXPECT := not-crossed
include $(dir $(lastword $(MAKEFILE_LIST)))../hfnf/hfnf.mk
