# kgd: a viscosity-dominated plane-strain hydraulic fracture against the M-vertex (see README.md).
# Targets (check, full, convergence, figures, clean) and variables: kgd.mk.
REGIME := M
AFTER := 0.2
FULL_AFTER := 0.2
include $(dir $(lastword $(MAKEFILE_LIST)))kgd.mk
