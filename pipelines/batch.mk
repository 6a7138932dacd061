# make -f Makefile.examples batch MESHES=dir/ [BATCH_K=6]: envelope and verify every mesh in a
# folder (each mesh one independent job: pipelines/envelope_one.sh), then one summary CSV.
MESHES ?= testdata
BATCH_K ?= 6
BATCH_OUT := $(OUT)/batch
BATCH_FILES := $(sort $(wildcard $(addprefix $(patsubst %/,%,$(MESHES))/*.,stl obj ply off gltf glb)))

define batch_job
$(BATCH_OUT)/$(basename $(notdir $(1)))/verify.json: $(1) $(FG_SAMPLE) $(FG_CLUSTER) $(FG_FIT) $(FG_VERIFY)
	BIN=$(BIN) SEED=$(SEED) pipelines/envelope_one.sh $(1) $$(@D) $(BATCH_K) || test -s $$@
BATCH_JOBS += $(BATCH_OUT)/$(basename $(notdir $(1)))/verify.json
endef
$(foreach f,$(BATCH_FILES),$(eval $(call batch_job,$(f))))

$(BATCH_OUT)/summary.csv: $(BATCH_JOBS) scripts/batch_summary.py
	$(PY) scripts/batch_summary.py $(BATCH_OUT) > $@.tmp && mv $@.tmp $@

batch: $(BATCH_OUT)/summary.csv
.PHONY: batch
