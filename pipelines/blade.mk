# One blade mesh through the envelope chain:
#   mesh -> cloud (fg-sample $(SAMPLE_ARGS): the mesh cloud by default) -> clusters (alpha search) -> envelope -> verification -> picture
# For a mesh $(MESH_DIR)/NAME.stl the outputs are $(OUT)/blades/NAME/{cloud.ply,clustered.ply,
# envelope.json,verify.json,envelope.png}. Wall times go to timing-*.json beside them (fg-fit's
# own solve time to timing-fit-solve.json, fg-verify's to timing-verify-run.json) so that the
# outputs themselves stay byte-identical across runs. Verification requires coverage 1.0: an
# envelope that leaves part of its blade outside fails make (exit 1 of fg-verify).
# K per mesh: K_NAME (default K_DEFAULT).
K_DEFAULT ?= 6

blade_k = $(if $(K_$(1)),$(K_$(1)),$(K_DEFAULT))

$(OUT)/blades/%/cloud.ply: $(MESH_DIR)/%.stl $(FG_SAMPLE)
	@mkdir -p $(@D)
	$(TIMEIT) $(@D)/timing-sample.json '$(FG_SAMPLE) $< $(SAMPLE_ARGS) --seed $(SEED) -q -o $@'

$(OUT)/blades/%/clustered.ply: $(OUT)/blades/%/cloud.ply $(FG_CLUSTER)
	$(TIMEIT) $(@D)/timing-cluster.json '$(FG_CLUSTER) $< -k $(call blade_k,$*) --alpha search $(CLUSTER_ARGS) --seed $(SEED) -q -o $@'

$(OUT)/blades/%/envelope.json: $(OUT)/blades/%/clustered.ply $(FG_FIT)
	$(TIMEIT) $(@D)/timing-fit.json '$(FG_FIT) $< --timing $(@D)/timing-fit-solve.json -q -o $@'

$(OUT)/blades/%/verify.json: $(OUT)/blades/%/envelope.json $(MESH_DIR)/%.stl $(FG_VERIFY)
	$(TIMEIT) $(@D)/timing-verify.json '$(FG_VERIFY) --mesh $(MESH_DIR)/$*.stl --envelope $< --seed $(SEED) -q \
	  -r $@ --timing $(@D)/timing-verify-run.json --require-coverage 1.0'

$(OUT)/blades/%/envelope.png: $(OUT)/blades/%/clustered.ply $(OUT)/blades/%/envelope.json $(MESH_DIR)/%.stl $(FG_PLOT)
	$(FG_PLOT) envelope --cloud $< --envelope $(@D)/envelope.json --mesh $(MESH_DIR)/$*.stl --title $* -q -o $@

blade_outputs = $(foreach n,$(1),$(addprefix $(OUT)/blades/$(n)/,cloud.ply clustered.ply envelope.json verify.json envelope.png))
