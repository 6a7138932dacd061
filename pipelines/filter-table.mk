# The paper's simulation 2 (section V.B, Fig. 7), rebuilt: three identical small-curvature
# surfaces (NACA 2403 plates, chord 0.16 m, span 0.12 m, normals along y) 0.2 m and 0.1 m apart,
# each enveloped by two super-ellipsoids through the envelope chain; a reference from
# [0.55, 0.2, 0.28] to [0.5, -0.3, 0.28] m spliced smoothly from five straight segments that runs
# into the surfaces roughly along their normals; FG-HOCBF, HOCBF and APF on the simulated Franka.
# Per method: safe-METHOD.csv, the deterministic report report-METHOD.json, and fg-filter's
# wall-clock figures timing-METHOD.json (QP and step times; outside the byte-identical set).
# filter_table.py recomputes every figure of the table from the safe trajectories.
FILTER_DIR := $(OUT)/filter
# fg-hocbf: the default (planned guidance, radial tip barrier); fg-hocbf-paper: the paper's
# reading (eqs. 15-19 guidance, eq. 15's sigma as the tip barrier) for the Fig. 7 comparison.
FILTER_METHODS ?= fg-hocbf fg-hocbf-paper hocbf apf
FILTER_ROBOT ?= franka
FILTER_K ?= 6
REF_DURATION ?= 10
REF_RATE ?= 1000
SCENE_ARGS ?= --naca 2403 --chord 0.16 --span 0.12 --cascade 3 --gaps 0.2,0.1 --position 0.52,-0.18,0.22
REF_WAYPOINTS ?= 0.55,0.2,0.28;0.57,0.07,0.28;0.48,-0.08,0.28;0.47,-0.24,0.28;0.5,-0.27,0.28;0.5,-0.3,0.28
# APF gives no guarantee: its run is written even when it enters an envelope. HOCBF and APF stall
# in front of the first plate by design: their unfinished task is a warning, not a failed run.
filter_args_apf = --allow-unsafe --allow-unfinished
filter_args_hocbf = --allow-unfinished
filter_args_fg-hocbf-paper = --guidance paper --barrier sigma
filter_method = $(if $(filter fg-hocbf-paper,$(1)),fg-hocbf,$(1))
# Tip speed barrier for all methods: at fg-filter's default 0.5 m/s the guided Franka came within
# 0.01 rad/s of a joint velocity limit at full resolution and broke it (-0.14 rad/s) on the 2 mm
# envelope; 0.3 m/s keeps a 0.25 rad/s margin on this scene.
FILTER_ARGS ?= --speed-limit 0.3
# The envelope of the comparison: n <= 4. The paper's reading (fg-hocbf-paper: eqs. 15-19's
# guidance, eq. 15's sigma as the tip barrier) fails on near-box super-ellipsoids: on this scene
# its torque QP needed a relaxation (fg-filter exit 1) with envelopes fitted at --max-exponent 5,
# 6, 8 and 16 (docs/guidance.md, docs/envelope.md); every method runs on the same envelope.
FILTER_ENVELOPE_ARGS ?= --max-exponent 4

$(FILTER_DIR)/scene.stl: $(FG_SCENE) pipelines/filter-table.mk
	@mkdir -p $(@D)
	$(FG_SCENE) $(SCENE_ARGS) -q -o $@

$(FILTER_DIR)/cloud.ply: $(FILTER_DIR)/scene.stl $(FG_SAMPLE)
	$(FG_SAMPLE) $< $(SAMPLE_ARGS) --seed $(SEED) -q -o $@

$(FILTER_DIR)/clustered.ply: $(FILTER_DIR)/cloud.ply $(FG_CLUSTER)
	$(FG_CLUSTER) $< -k $(FILTER_K) --alpha search $(FILTER_ENVELOPE_ARGS) $(CLUSTER_ARGS) --seed $(SEED) -q -o $@

$(FILTER_DIR)/envelope.json: $(FILTER_DIR)/clustered.ply $(FG_FIT)
	$(FG_FIT) $< $(FILTER_ENVELOPE_ARGS) --timing $(FILTER_DIR)/timing-fit-solve.json -q -o $@

$(FILTER_DIR)/verify.json: $(FILTER_DIR)/envelope.json $(FILTER_DIR)/scene.stl $(FG_VERIFY)
	$(FG_VERIFY) --mesh $(FILTER_DIR)/scene.stl --envelope $< --seed $(SEED) -q -r $@ \
	  --timing $(FILTER_DIR)/timing-verify-run.json --require-coverage 1.0

$(FILTER_DIR)/reference.csv: scripts/make_reference.py pipelines/filter-table.mk
	@mkdir -p $(@D)
	$(PY) scripts/make_reference.py --waypoints "$(REF_WAYPOINTS)" --duration $(REF_DURATION) --rate $(REF_RATE) -o $@

$(FILTER_DIR)/safe-%.csv: $(FILTER_DIR)/envelope.json $(FILTER_DIR)/reference.csv $(FG_FILTER)
	$(FG_FILTER) --envelope $< --method $(call filter_method,$*) --robot $(FILTER_ROBOT) $(FILTER_ARGS) $(filter_args_$*) -q \
	  --report $(FILTER_DIR)/report-$*.json --timing $(FILTER_DIR)/timing-$*.json \
	  $(FILTER_DIR)/reference.csv -o $@

FILTER_SAFE := $(foreach m,$(FILTER_METHODS),$(FILTER_DIR)/safe-$(m).csv)

$(OUT)/filter-table.csv: $(FILTER_SAFE) $(FILTER_DIR)/verify.json scripts/filter_table.py scripts/fgpy.py
	$(PY) scripts/filter_table.py --dir $(FILTER_DIR) --methods "$(FILTER_METHODS)" --robot $(FILTER_ROBOT) \
	  --csv $@ --md $(OUT)/filter-table.md --timing-csv $(OUT)/timing-filter-table.csv

$(OUT)/fig7.png: $(FILTER_SAFE) $(FG_PLOT)
	$(FG_PLOT) trajectories --envelope $(FILTER_DIR)/envelope.json --ref $(FILTER_DIR)/reference.csv \
	  $(foreach m,$(FILTER_METHODS),--safe $(m)=$(FILTER_DIR)/safe-$(m).csv) -q -o $@

# The endoscope's own view: the camera at the tip looking along the tool axis (from the q
# columns), 8 frames over the passage through the plates, 20-80% of the reference's duration
# (t 2-8 s at the default 10 s: on the FG-HOCBF run the tip crosses the first plate's plane at
# about 2.4 s and the last's at about 6.7 s, and its tracking error exceeds 5 mm from 2.0 s to
# 7.3 s; before and after, the scope looks down into empty space: over the whole run 3 of 8
# frames show the envelope, over 2-8 s 6 of 8; docs/pictures.md).
ENDOSCOPE_ARGS ?= --frames 8 --from $(shell awk 'BEGIN { print 0.2 * $(REF_DURATION) }') \
  --to $(shell awk 'BEGIN { print 0.8 * $(REF_DURATION) }')
$(OUT)/endoscope.png: $(FILTER_DIR)/safe-fg-hocbf.csv $(FILTER_DIR)/scene.stl $(FG_PLOT)
	$(FG_PLOT) endoscope --mesh $(FILTER_DIR)/scene.stl --envelope $(FILTER_DIR)/envelope.json \
	  --safe $< $(ENDOSCOPE_ARGS) -q -o $@

# The whole arm (links 1-7 and the endoscope as the filter's capsules) at 6 instants of the
# FG-HOCBF run, with the envelope. fg-plot refuses a CSV written with another
# tool (its tip from q would not match x,y,z): pass the run's --tool-length/--tool-radius here too.
$(OUT)/arm.png: $(FILTER_DIR)/safe-fg-hocbf.csv $(FILTER_DIR)/envelope.json $(FG_PLOT)
	$(FG_PLOT) arm --envelope $(FILTER_DIR)/envelope.json --safe $< --frames 6 -q -o $@

filter-table: $(OUT)/filter-table.csv $(OUT)/fig7.png $(OUT)/endoscope.png $(OUT)/arm.png
.PHONY: filter-table
