# One blade mesh through the envelope chain:
#   mesh -> cloud (cover sampling) -> clusters (alpha search) -> envelope -> verification -> picture
# For a mesh testdata/NAME.stl the outputs are $(OUT)/blades/NAME/{cloud.ply,clustered.ply,
# envelope.json,verify.json,envelope.png}; timings go to timing-*.json beside them so that the
# outputs themselves stay byte-identical across runs.
# K per mesh: K_NAME (default K_DEFAULT).
K_DEFAULT ?= 6

blade_k = $(if $(K_$(1)),$(K_$(1)),$(K_DEFAULT))

$(OUT)/blades/%/cloud.ply: testdata/%.stl $(FG_SAMPLE)
	@mkdir -p $(@D)
	$(FG_SAMPLE) $< --seed $(SEED) -q -o $@

$(OUT)/blades/%/clustered.ply: $(OUT)/blades/%/cloud.ply $(FG_CLUSTER)
	$(TIMEIT) $(@D)/timing-cluster.json '$(FG_CLUSTER) $< -k $(call blade_k,$*) --alpha search --seed $(SEED) -q -o $@'

$(OUT)/blades/%/envelope.json: $(OUT)/blades/%/clustered.ply $(FG_FIT)
	$(TIMEIT) $(@D)/timing-fit.json '$(FG_FIT) $< -q -o $@'

$(OUT)/blades/%/verify.json: $(OUT)/blades/%/envelope.json testdata/%.stl $(FG_VERIFY)
	$(TIMEIT) $(@D)/timing-verify.json '$(FG_VERIFY) --mesh testdata/$*.stl --envelope $< --seed $(SEED) -q -r $@ --require-coverage 1.0'

$(OUT)/blades/%/envelope.png: $(OUT)/blades/%/clustered.ply $(OUT)/blades/%/envelope.json $(FG_PLOT)
	$(FG_PLOT) envelope --cloud $< --envelope $(@D)/envelope.json -q -o $@

blade_outputs = $(foreach n,$(1),$(addprefix $(OUT)/blades/$(n)/,cloud.ply clustered.ply envelope.json verify.json envelope.png))
