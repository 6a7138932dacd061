# The comparison of the paper's Fig. 6: sphere, mvse, paper and optimal envelopes of every blade
# (and mvee, the outside anchor: a plain minimum-volume ellipsoid, n = 1, per Euclidean cluster)
# in TABLE_MESHES for every K in TABLE_K, then one table (CSV and Markdown) of total volume,
# points outside (must be 0, counted by an independent evaluation) and solution time.
# Runs share the blade's cloud ($(OUT)/blades/NAME/cloud.ply). Per run: the envelope
# $(OUT)/table/NAME/METHOD-kK.json, fg-fit's solve time timing-fit-METHOD-kK.json and the wall time
# of cluster + fit timing-METHOD-kK.json; the times go to timing-envelope-table.csv only.
TABLE_MESHES ?= rotor37_blade rotor67_blade
TABLE_K ?= 2 4 6 8
TABLE_METHODS ?= sphere mvee mvse paper optimal

# Clustering per method: the baselines use Euclidean k-means (alpha = 0) as the paper does; ours
# search alpha with the objective of the fit that follows.
cluster_args_sphere  = --alpha 0
cluster_args_mvse    = --alpha 0
cluster_args_mvee    = --alpha 0
cluster_args_paper   = --alpha search --method paper
cluster_args_optimal = --alpha search --method optimal

define table_run
$(OUT)/table/$(1)/$(2)-k$(3).json: $(OUT)/blades/$(1)/cloud.ply $(FG_CLUSTER) $(FG_FIT)
	@mkdir -p $$(@D)
	$(TIMEIT) $$(@D)/timing-$(2)-k$(3).json '$(FG_CLUSTER) $$< -k $(3) $(cluster_args_$(2)) $(CLUSTER_ARGS) --seed $(SEED) -q | \
	  $(FG_FIT) --method $(2) --timing $$(@D)/timing-fit-$(2)-k$(3).json -q -o $$@'
TABLE_RUNS += $(OUT)/table/$(1)/$(2)-k$(3).json
endef
$(foreach m,$(TABLE_MESHES),$(foreach meth,$(TABLE_METHODS),$(foreach k,$(TABLE_K),$(eval $(call table_run,$(m),$(meth),$(k))))))

# One recipe writes the CSV, the Markdown and the timing CSV (only this rule writes them).
$(OUT)/envelope-table.csv: $(TABLE_RUNS) scripts/envelope_table.py scripts/fgpy.py
	$(PY) scripts/envelope_table.py --out $(OUT) --meshes "$(TABLE_MESHES)" --methods "$(TABLE_METHODS)" --k "$(TABLE_K)" \
	  --csv $@ --md $(OUT)/envelope-table.md --timing-csv $(OUT)/timing-envelope-table.csv

$(OUT)/envelope-sweep.png: $(OUT)/envelope-table.csv $(FG_PLOT)
	$(FG_PLOT) sweep --table $< -q -o $@

envelope-table: $(OUT)/envelope-table.csv $(OUT)/envelope-sweep.png
.PHONY: envelope-table
