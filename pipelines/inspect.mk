# The inspection job: rotor37_sector5 placed in the Panda's workspace as a sector of a horizontal
# engine (its axis along world y, the sector's middle radial direction 10 degrees off vertical),
# enveloped blade by blade, its passages measured (fg-verify query), an endoscope reference made
# from the passages' centrelines (scripts/inspect_reference.py: three targets inside passages at
# mid depth, one blocked target 2 mm from a blade; approach along each passage's chord with the
# tool axis along it, 1 s settle, 2 s dwell, retreat), filtered by fg-hocbf and hocbf, checked
# independently against the real mesh triangles and the link meshes (scripts/check_trajectory.py),
# summarised per target in $(OUT)/inspect/README.md.
#   make -f Makefile.examples inspect
# fg-filter exits 1 on these runs by design (the blocked target is missed): the recipe records the
# exit status and the summary requires exactly that target missed and the others reached.
INSPECT_DIR := $(OUT)/inspect
INSPECT_MESH ?= $(MESH_DIR)/rotor37_sector5.stl
# Rotation (mesh z, the engine axis, to world y; the sector's middle radial direction to
# (-sin 10 deg, 0, cos 10 deg)) and translation (mid span of the middle blade to (0.55, 0, 0.25) m).
INSPECT_TRANSFORM ?= -0.986680794517,0.162668404218,0,0.587334358198,0,0,1,-0.0215,0.162668404218,0.986680794517,0,0.0382663331024
INSPECT_K ?= 6
INSPECT_TARGETS ?= --target 0:0.5 --target 1:0.5 --target 2:0.4 --blocked 3:0.5:0.002 --settle 1.0
# A 6 mm endoscope, 0.10 m from the flange.
INSPECT_TOOL ?= --tool-radius 0.003 --tool-length 0.10
INSPECT_METHODS ?= fg-hocbf hocbf
# The nominal torque by 6-D inverse dynamics with the reference's acceleration (fg-filter
# --tracking decoupled): the tip follows the approach without the mm lag of eq. 20's PD alone,
# so a dwell changes nothing of the path.
INSPECT_FILTER_ARGS ?= --tracking decoupled
PYN ?= /usr/bin/python3

$(INSPECT_DIR)/envelope.json: $(INSPECT_MESH) $(FG_SAMPLE) $(FG_CLUSTER) $(FG_FIT) pipelines/inspect.mk
	@mkdir -p $(@D)
	$(FG_SAMPLE) $< --transform $(INSPECT_TRANSFORM) $(SAMPLE_ARGS) --seed $(SEED) -q | \
	  $(FG_CLUSTER) -k $(INSPECT_K) --k-per-part --alpha search $(CLUSTER_ARGS) --seed $(SEED) -q | \
	  $(FG_FIT) -q -o $@

$(INSPECT_DIR)/verify.json: $(INSPECT_DIR)/envelope.json $(FG_VERIFY)
	$(FG_VERIFY) --mesh $(INSPECT_MESH) --transform $(INSPECT_TRANSFORM) --envelope $< --seed $(SEED) -q \
	  --require-coverage 1.0 -r $@

$(INSPECT_DIR)/passages.json: $(INSPECT_DIR)/envelope.json $(FG_VERIFY)
	$(FG_VERIFY) query --mesh $(INSPECT_MESH) --transform $(INSPECT_TRANSFORM) --envelope $< --axis 0,0,1 \
	  --stations 15 -q -r $@

$(INSPECT_DIR)/reference.csv: $(INSPECT_DIR)/passages.json scripts/inspect_reference.py
	$(PY) scripts/inspect_reference.py $< $(INSPECT_TARGETS) -o $@

$(INSPECT_DIR)/safe-%.csv: $(INSPECT_DIR)/envelope.json $(INSPECT_DIR)/reference.csv $(FG_FILTER)
	rc=0; $(FG_FILTER) --envelope $< --method $* $(INSPECT_TOOL) $(INSPECT_FILTER_ARGS) -q $(INSPECT_DIR)/reference.csv \
	  --report $(INSPECT_DIR)/report-$*.json --timing $(INSPECT_DIR)/timing-$*.json -o $@.tmp \
	  2> $(INSPECT_DIR)/filter-$*.err || rc=$$?; echo $$rc > $(INSPECT_DIR)/filter-$*.rc; \
	  test $$rc -le 1 && mv $@.tmp $@

$(INSPECT_DIR)/check-%.json: $(INSPECT_DIR)/safe-%.csv $(INSPECT_DIR)/envelope.json scripts/check_trajectory.py
	rc=0; $(PYN) scripts/check_trajectory.py $< --envelope $(INSPECT_DIR)/envelope.json --mesh $(INSPECT_MESH) \
	  --transform=$(INSPECT_TRANSFORM) $(INSPECT_TOOL) --stride 5 -o $@ 2> $@.err || rc=$$?; \
	  test $$rc -le 1

# The arm seen along the engine axis (the passages open towards the viewer), with the blades.
$(INSPECT_DIR)/arm-%.png: $(INSPECT_DIR)/safe-%.csv $(INSPECT_DIR)/envelope.json $(FG_PLOT)
	$(FG_PLOT) arm --envelope $(INSPECT_DIR)/envelope.json --safe $< $(INSPECT_TOOL) --mesh $(INSPECT_MESH) \
	  --transform=$(INSPECT_TRANSFORM) --view=-90,20 --frames 4 -q -o $@

# The distance to each target over time, and the cross-section at the tip in the middle of each
# reached target's dwell (mesh, envelope, endoscope shaft).
$(INSPECT_DIR)/targets-%.png: $(INSPECT_DIR)/safe-%.csv $(FG_PLOT)
	$(FG_PLOT) targets --safe $< --report $(INSPECT_DIR)/report-$*.json --reference $(INSPECT_DIR)/reference.csv -q -o $@
INSPECT_SECTIONS ?= 1 2 3
$(INSPECT_DIR)/section-fg-hocbf-%.png: $(INSPECT_DIR)/safe-fg-hocbf.csv $(FG_PLOT)
	$(FG_PLOT) section --mesh $(INSPECT_MESH) --transform=$(INSPECT_TRANSFORM) --envelope $(INSPECT_DIR)/envelope.json \
	  --safe $< --target $* --report $(INSPECT_DIR)/report-fg-hocbf.json --reference $(INSPECT_DIR)/reference.csv \
	  $(INSPECT_TOOL) -q -o $@

INSPECT_OUT := $(foreach m,$(INSPECT_METHODS),$(INSPECT_DIR)/safe-$(m).csv $(INSPECT_DIR)/check-$(m).json \
  $(INSPECT_DIR)/arm-$(m).png $(INSPECT_DIR)/targets-$(m).png) \
  $(foreach k,$(INSPECT_SECTIONS),$(INSPECT_DIR)/section-fg-hocbf-$(k).png)
$(INSPECT_DIR)/README.md: $(INSPECT_OUT) $(INSPECT_DIR)/verify.json scripts/inspect_summary.py
	$(PYN) scripts/inspect_summary.py $(INSPECT_DIR) --mesh $(INSPECT_MESH) --transform="$(INSPECT_TRANSFORM)" \
	  --methods "$(INSPECT_METHODS)" $(INSPECT_TOOL) > $@.tmp && mv $@.tmp $@

inspect: $(INSPECT_DIR)/README.md
.PHONY: inspect
