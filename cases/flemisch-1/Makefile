# flemisch-1 (see README.md).
MESH_SIZES := 40,20,10
SMOKE_SIZES := 40,20
include ../case.mk
