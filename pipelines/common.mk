# Shared settings for every pipeline fragment. Override on the command line:
#   make -f Makefile.examples BIN=build/bin OUT=out SEED=1
BIN  ?= build/bin
OUT  ?= out
SEED ?= 1
PY   ?= python3
TIMEIT := scripts/timeit.sh

FG_SAMPLE  := $(BIN)/fg-sample
FG_CLUSTER := $(BIN)/fg-cluster
FG_FIT     := $(BIN)/fg-fit
FG_VERIFY  := $(BIN)/fg-verify
FG_FILTER  := $(BIN)/fg-filter
FG_PLOT    := $(BIN)/fg-plot
FG_SCENE   := $(BIN)/fg-scene

# Keep outputs when a later step fails, delete a target whose recipe failed.
.DELETE_ON_ERROR:
.SECONDARY:
