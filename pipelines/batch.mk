# make -f Makefile.examples batch MESHES=dir/ [BATCH_K=6] [-j2]: envelope and verify every mesh (K per blade)
# in a folder (.stl .obj .ply .off .gltf .glb; each mesh one independent job,
# pipelines/envelope_one.sh, the same command pipelines/jobs.sh lists for xargs, GNU parallel and
# Slurm), then one summary CSV $(BATCH_OUT)/summary.csv (mesh, status, K, alpha, total and union
# volume, coverage, clearance) and its times $(BATCH_OUT)/timing-summary.csv.
# A job whose tool fails fails make; a mesh the envelope does not fully cover is not an error
# here: it is listed with status 'uncovered' (and named on stderr).
MESHES ?= testdata
BATCH_K ?= 6
BATCH_OUT := $(OUT)/batch
BATCH_FILES := $(sort $(wildcard $(addprefix $(patsubst %/,%,$(MESHES))/*.,stl obj ply off gltf glb)))

define batch_job
$(BATCH_OUT)/$(basename $(notdir $(1)))/verify.json: $(1) $(FG_SAMPLE) $(FG_CLUSTER) $(FG_FIT) $(FG_VERIFY) pipelines/envelope_one.sh
	BIN=$(BIN) SEED=$(SEED) SAMPLE_ARGS="$(SAMPLE_ARGS)" CLUSTER_ARGS="$(CLUSTER_ARGS)" \
	  pipelines/envelope_one.sh $(1) $$(@D) $(BATCH_K) || [ $$$$? -eq 1 ]
BATCH_JOBS += $(BATCH_OUT)/$(basename $(notdir $(1)))/verify.json
endef
$(foreach f,$(BATCH_FILES),$(eval $(call batch_job,$(f))))

$(BATCH_OUT)/summary.csv: $(BATCH_JOBS) scripts/batch_summary.py
	@test -n "$(BATCH_FILES)" || { echo "error: $(MESHES): no mesh files (.stl .obj .ply .off .gltf .glb)" >&2; exit 2; }
	$(PY) scripts/batch_summary.py $(BATCH_OUT) --timing-csv $(BATCH_OUT)/timing-summary.csv > $@.tmp && mv $@.tmp $@

batch: $(BATCH_OUT)/summary.csv
.PHONY: batch
