# The `build` target of every case Makefile, included after its default goal.
# SKIP_BUILD=1: the caller (CTest) has built the tools already.
build:
ifndef SKIP_BUILD
	@$(MAKE) -s -C $(ROOT) build >/dev/null
endif
