# The guidance comparison: 300 seeded Franka scenes (the whole-body property generator's
# scenes and multi-plate cascades with gaps of 0.04-0.1 m), each filtered by FG-HOCBF (planned
# guidance, the default), FG-HOCBF with the paper's guidance, HOCBF and APF, every run checked
# by the test's own FK and finite differences. Not part of `all` (about 10 min on 2 idle cores).
GUIDANCE_DIR := $(OUT)/guidance
GUIDANCE_TEST := $(FG_BUILD)/libsafety/whole_body_property_test

$(GUIDANCE_TEST): $(FG_SOURCES)
	env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL FG_BUILD_DIR=$(FG_BUILD) bash scripts/build.sh --target whole_body_property_test

$(GUIDANCE_DIR)/scenes.csv: $(GUIDANCE_TEST)
	@mkdir -p $(@D)
	FG_GUIDANCE_CSV=$@.tmp $(GUIDANCE_TEST) --gtest_also_run_disabled_tests \
	  --gtest_filter=GuidanceComparison.DISABLED_Scenes300 > $(GUIDANCE_DIR)/test.log && mv $@.tmp $@

$(OUT)/guidance-comparison.md: $(GUIDANCE_DIR)/scenes.csv scripts/guidance_histogram.py scripts/fgpy.py
	$(PY) scripts/guidance_histogram.py $< --png $(OUT)/guidance-histogram.png --md $@

guidance-comparison: $(OUT)/guidance-comparison.md
.PHONY: guidance-comparison
