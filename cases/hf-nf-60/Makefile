# hf-nf-60: a hydraulic fracture meets two natural fractures at 60 deg (README.md).
# Targets and variables: ../hfnf/hfnf.mk.
EXPECT := not-crossed
include $(dir $(lastword $(MAKEFILE_LIST)))../hfnf/hfnf.mk
