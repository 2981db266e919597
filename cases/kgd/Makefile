# kgd: a viscosity-dominated plane-strain hydraulic fracture against the M-vertex (see README.md).
# Targets (check, full, convergence, figures, clean) and variables: kgd.mk; and `make anywhere`: the same
# fracture grown without a path (anywhere.toml, README.md "Grown without a path"; ~30 min on one core).
REGIME := M
AFTER := 0.2
FULL_AFTER := 0.2
include $(dir $(lastword $(MAKEFILE_LIST)))kgd.mk

.PHONY: anywhere
anywhere: build
	$(RUN) --after $(AFTER) --scene anywhere.toml $(if $(RESULTS),--results $(RESULTS))
