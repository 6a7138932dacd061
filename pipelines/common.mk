# Shared settings for every pipeline fragment. Override on the command line:
#   make -f Makefile.examples BIN=build/bin OUT=out SEED=1 MESH_DIR=testdata
# Run from the repository root (recipes call scripts/ and pipelines/ by relative path).
FG_BUILD ?= build
BIN      ?= $(FG_BUILD)/bin
OUT      ?= out
SEED     ?= 1
PY       ?= python3
MESH_DIR ?= testdata
TIMEIT   := scripts/timeit.sh
# Extra flags for every fg-sample / fg-cluster call (empty: the tools' defaults). The CI test uses
# them for a smaller configuration, e.g. SAMPLE_ARGS="--mesh-vertices --max-edge 0.004" CLUSTER_ARGS="--evaluations 8".
SAMPLE_ARGS  ?=
CLUSTER_ARGS ?=

FG_SAMPLE  := $(BIN)/fg-sample
FG_CLUSTER := $(BIN)/fg-cluster
FG_FIT     := $(BIN)/fg-fit
FG_VERIFY  := $(BIN)/fg-verify
FG_FILTER  := $(BIN)/fg-filter
FG_PLOT    := $(BIN)/fg-plot
FG_SCENE   := $(BIN)/fg-scene
FG_TOOLS   := $(FG_SAMPLE) $(FG_CLUSTER) $(FG_FIT) $(FG_VERIFY) $(FG_FILTER) $(FG_PLOT) $(FG_SCENE)

# make builds the tools it runs (and rebuilds them when a source changed): one cmake build for all
# of them (never two at once in one build folder, even under -j), recorded in a stamp, so that a
# second run does nothing. A tool the build did not relink keeps its time, so only what depends on
# a changed tool is redone. With BIN pointing elsewhere (installed tools), make only uses them.
ifeq ($(BIN),$(FG_BUILD)/bin)
FG_SOURCES := $(shell find CMakeLists.txt geometry formats libenvelope libsafety libplot tools \
                \( -name '*.cpp' -o -name '*.hpp' -o -name '*.in' -o -name CMakeLists.txt \) -print 2>/dev/null) \
              testdata/franka/panda.json
$(FG_BUILD)/.tools.stamp: $(FG_SOURCES)
	env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL FG_BUILD_DIR=$(FG_BUILD) bash scripts/build.sh --target $(notdir $(FG_TOOLS))
	@touch $@
$(FG_TOOLS): $(FG_BUILD)/.tools.stamp ;
endif

# Every recipe line runs in bash with errexit and pipefail: a failing tool anywhere in a pipe
# fails its target (and make), never a silent skip.
SHELL := /bin/bash
.SHELLFLAGS := -eo pipefail -c

# Delete a target whose recipe failed (so a rerun redoes it); keep intermediate files (so a second
# run does nothing).
.DELETE_ON_ERROR:
.SECONDARY:
