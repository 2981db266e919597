# kgd-toughness: a toughness-dominated plane-strain hydraulic fracture against the K-vertex (README.md).
# Targets (check, full, convergence, figures, clean) and variables: ../kgd/kgd.mk.
REGIME := K
AFTER := 0.25
FULL_AFTER := 0.25
include $(dir $(lastword $(MAKEFILE_LIST)))../kgd/kgd.mk
