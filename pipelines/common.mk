# Shared settings for every pipeline fragment. Override on the command line:
#   make -f Makefile.examples BIN=build/bin OUT=out SEED=1 MESH_DIR=testdata
# Run from the repository root (recipes call scripts/ and pipelines/ by relative path).
BIN      ?= build/bin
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

# Every recipe line runs in bash with errexit and pipefail: a failing tool anywhere in a pipe
# fails its target (and make), never a silent skip.
SHELL := /bin/bash
.SHELLFLAGS := -eo pipefail -c

# Delete a target whose recipe failed (so a rerun redoes it); keep intermediate files (so a second
# run does nothing).
.DELETE_ON_ERROR:
.SECONDARY:
