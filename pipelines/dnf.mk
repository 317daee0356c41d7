# pipelines/dnf.mk: the DNF pipeline as make rules (included by the top-level Makefile).
#
#   make demo                                   built-in animals, demo preset, runs/demo/
#   make pipeline DATA=path/to/*.anime PRESET=paper OUT=runs/x
#
# From raw sequences to generated animations:
#   DATA --manifest.sh--> OUT/manifest.tsv (train/test split)
#   seq --mesh-sample--> OUT/samples/NAME.motion.h5     seq --sdf-bake--> OUT/samples/NAME.sdf.h5
#   train sdf samples --fit-shape--> OUT/fields/shape-field.h5
#   train motion samples + shape field --fit-motion--> OUT/fields/motion-field.h5
#   field + samples --svd-compress--> OUT/dict/shape-dict.h5, OUT/dict/motion-dict.h5
#   dicts --train-shape/train-motion--> OUT/priors/shape-prior.h5, OUT/priors/motion-prior.h5
#   priors --sample--> OUT/generated.h5 --extract--> OUT/generated/*.{anime,glb,vdb}
#   generated vs test (and train) split --evaluate--> OUT/metrics.json; --render--> OUT/preview.png
#   all of it --report--> OUT/report/index.html (open it in a browser)
# Every recipe passes --force: make decides when an output is out of date. Every stage runs
# through pipelines/stage-time.sh, which appends its time to OUT/logs/stage-times.tsv.

PRESET ?= demo
OUT ?= runs/$(PRESET)
# DATA: a folder (with manifest.tsv, or .anime/.h5 files) or a list/glob of sequence files.
# Left empty, the built-in synthetic animals are generated into OUT/data.
DATA ?=
# SAMPLES: generated sequences; empty = as many as the test split has (the paper's protocol).
SAMPLES ?=
FRAMES ?= 16
SEED ?= 1
# Built-in data set size (used when DATA is empty).
IDENTITIES ?= 8
MOTIONS ?= 3
DEVICE ?= auto
# Prefix of the training commands (fit-*, svd-compress, train-*): e.g. "srun --ntasks=4" inside a
# Slurm allocation, so they run as data-parallel ranks (pipelines/slurm/submit.sh sets it).
LAUNCH ?=
# Extra options per stage, e.g. FIT_SHAPE_FLAGS="--epochs 50".
MESH_SAMPLE_FLAGS ?=
SDF_BAKE_FLAGS ?=
FIT_SHAPE_FLAGS ?=
FIT_MOTION_FLAGS ?=
SVD_SHAPE_FLAGS ?=
SVD_MOTION_FLAGS ?=
TRAIN_SHAPE_FLAGS ?=
TRAIN_MOTION_FLAGS ?=
SAMPLE_FLAGS ?=
EXTRACT_FLAGS ?=
EVALUATE_FLAGS ?=
# The pipeline's own metrics also score this many random draws of training sequences (as many
# as the samples) against the test split: what reproducing the training data scores at this set
# size, the yardstick for the generated set (metrics.json train_draws; a row of the ablation).
TRAIN_DRAWS ?= 200

# Each stage depends on a stamp of the one preset section it reads, $(OUT)/.preset/SECTION.json,
# rewritten only when that section changes: editing motion_diffusion reruns train-motion and what
# follows it, not the sampling and fitting before it. The preset is a file, or a built-in name
# (pipelines/presets/NAME.json, which the programs embed when they are built).
PRESET_SOURCE := $(or $(wildcard $(PRESET)),$(wildcard pipelines/presets/$(PRESET).json))
# The baselines' dictionaries (ablation) read only these keys: their fine-tuning settings are
# unused (no fine-tuning), so tuning the fine-tuning does not retrain the baselines. The svd
# baseline truncates to k; the latent one keeps every component whatever k is, so its shape
# dictionary reads only the clamp (its error measure) and its motion dictionary no key at all.
PRESET_SECTIONS := mesh_sample sdf_bake shape_field motion_field shape_dict motion_dict shape_diffusion \
  motion_diffusion sample extract evaluate shape_dict.svd=k,clamp shape_dict.latent=clamp motion_dict.svd=k motion_dict.latent=
stamp = $(if $(PRESET_SOURCE),$(OUT)/.preset/$(1).json)
P := --preset $(PRESET) --seed $(SEED) --force
T := $(P) --device $(DEVICE)
# Prefix of every stage's command: runs it and logs its wall-clock seconds for the report.
TIMED = pipelines/stage-time.sh $(OUT)/logs/stage-times.tsv $@

.PHONY: demo pipeline ablation animate outputs samples fields dicts priors generate metrics preview report manifest

# ---------------------------------------------------------------------------------------------
# The built-in data set.
ifeq ($(strip $(DATA)),)
DATA_ARG := $(OUT)/data
$(OUT)/data/manifest.tsv: | $(BIN)/synth-animals
	$(TIMED) $(BIN)/synth-animals --out $(OUT)/data --identities $(IDENTITIES) --motions $(MOTIONS) \
	  --frames $(FRAMES) --seed $(SEED) --force
DATA_DEPS := $(OUT)/data/manifest.tsv
else
DATA_ARG := $(DATA)
DATA_DEPS := $(wildcard $(DATA) $(addsuffix /manifest.tsv,$(DATA)))
endif

$(OUT)/manifest.tsv: $(DATA_DEPS)
	@mkdir -p $(@D)
	$(TIMED) pipelines/manifest.sh $(DATA_ARG) >$@.tmp && mv $@.tmp $@

# manifest.mk turns the manifest into make variables; make re-reads it when it changes.
$(OUT)/manifest.mk: $(OUT)/manifest.tsv pipelines/manifest-to-make.awk
	awk -F'\t' -f pipelines/manifest-to-make.awk $< >$@.tmp && mv $@.tmp $@

manifest: $(OUT)/manifest.tsv

# Only pipeline goals read the manifest (so `make help` never generates data).
PIPELINE_GOALS := pipeline ablation outputs samples fields dicts priors generate metrics preview report $(OUT)/%
# (Not while animating a mesh: that reads a finished run and must never remake its data.)
ANIMATING ?=
ifneq ($(filter $(PIPELINE_GOALS),$(MAKECMDGOALS)),)
ifeq ($(ANIMATING),)
-include $(OUT)/manifest.mk
ifneq ($(PRESET_SOURCE),)
PRESET_STAMPS := $(shell pipelines/preset-stamps.sh $(PRESET_SOURCE) $(OUT)/.preset $(PRESET_SECTIONS) || echo "dnf.mk: the preset stamps in $(OUT)/.preset could not be written")
ifneq ($(PRESET_STAMPS),)
$(error $(PRESET_STAMPS))
endif
endif
endif
endif
ALL_NAMES ?=
TRAIN_NAMES ?=
TEST_NAMES ?=
SAMPLE_COUNT = $(or $(SAMPLES),$(words $(TEST_NAMES)))

src = $(SRC_$(1))
SDF_TRAIN := $(TRAIN_NAMES:%=$(OUT)/samples/%.sdf.h5)
MOTION_TRAIN := $(TRAIN_NAMES:%=$(OUT)/samples/%.motion.h5)

# ---------------------------------------------------------------------------------------------
# Per-sequence stages (embarrassingly parallel: make -j, or Slurm job arrays).
define sequence_rules
$(OUT)/samples/$(1).sdf.h5: $(SRC_$(1)) $(call stamp,sdf_bake) | $(BIN)/sdf-bake
	@mkdir -p $$(@D)
	$$(TIMED) $(BIN)/sdf-bake $$< -o $$@ $(P) --quiet $(SDF_BAKE_FLAGS)
$(OUT)/samples/$(1).motion.h5: $(SRC_$(1)) $(call stamp,mesh_sample) | $(BIN)/mesh-sample
	@mkdir -p $$(@D)
	$$(TIMED) $(BIN)/mesh-sample $$< -o $$@ $(P) --quiet --frames $(FRAMES) $(MESH_SAMPLE_FLAGS)
endef
$(foreach n,$(ALL_NAMES),$(eval $(call sequence_rules,$(n))))

samples: $(SDF_TRAIN) $(MOTION_TRAIN)

# ---------------------------------------------------------------------------------------------
# Fields, dictionaries and priors learn from the train split only.
$(OUT)/fields/shape-field.h5: $(SDF_TRAIN) $(call stamp,shape_field) | $(BIN)/fit-shape
	@mkdir -p $(@D)
	$(TIMED) $(LAUNCH) $(BIN)/fit-shape $(SDF_TRAIN) -o $@ $(T) $(FIT_SHAPE_FLAGS)

$(OUT)/fields/motion-field.h5: $(MOTION_TRAIN) $(OUT)/fields/shape-field.h5 $(call stamp,motion_field) | $(BIN)/fit-motion
	@mkdir -p $(@D)
	$(TIMED) $(LAUNCH) $(BIN)/fit-motion $(MOTION_TRAIN) --shape-field $(OUT)/fields/shape-field.h5 -o $@ $(T) $(FIT_MOTION_FLAGS)

fields: $(OUT)/fields/shape-field.h5 $(OUT)/fields/motion-field.h5

# `make pipeline` bakes and samples the sequences JOBS at a time (each is one process on one
# core, about 0.3 s a sequence in the demo), then runs the fields and dictionaries one after the
# other (each uses every core), then trains the two priors at once, each on half the cores
# (PRIOR_THREADS): a transformer step is many small ops that one core dispatches nearly as fast
# as two (train-motion, 15 demo epochs: 13.2 s on 1 thread, 13.0 s on 2), so the shape prior's
# training hides behind the motion prior's. Flags that name --threads win; under LAUNCH the priors train one after the other.
PRIOR_THREADS ?=
prior_threads = $(if $(and $(PRIOR_THREADS),$(if $(findstring --threads,$(1)),,1)),--threads $(PRIOR_THREADS))
PRIOR_JOBS = $(if $(strip $(LAUNCH)),1,2)
PRIOR_SPLIT = $(if $(strip $(LAUNCH)),,PRIOR_THREADS=$(HALF_THREADS))
HALF_THREADS = $(shell n=$$(( $(JOBS) / 2 )); [ $$n -ge 1 ] || n=1; echo $$n)

# From the fields to the metrics, for one dictionary variant in folder R = $(1) (svd-compress
# --variant $(2)): the pipeline's own chain is R = OUT with variant dnf; `make ablation` adds
# R = OUT/ablation/latent and OUT/ablation/svd, the baselines, on the same fields, samples and
# split. Everything but the dictionaries' variant is the same.
define variant_chain
$(1)/dict/shape-dict.h5: $(OUT)/fields/shape-field.h5 $(SDF_TRAIN) $(call stamp,shape_dict$(if $(filter-out dnf,$(2)),.$(2))) | $(BIN)/svd-compress
	@mkdir -p $$(@D)
	$$(TIMED) $(LAUNCH) $(BIN)/svd-compress --field $$< $(SDF_TRAIN) -o $$@ $(T) --variant $(2) $(SVD_SHAPE_FLAGS)

$(1)/dict/motion-dict.h5: $(OUT)/fields/motion-field.h5 $(MOTION_TRAIN) $(call stamp,motion_dict$(if $(filter-out dnf,$(2)),.$(2))) | $(BIN)/svd-compress
	@mkdir -p $$(@D)
	$$(TIMED) $(LAUNCH) $(BIN)/svd-compress --field $$< $(MOTION_TRAIN) -o $$@ $(T) --variant $(2) $(SVD_MOTION_FLAGS)

$(1)/priors/shape-prior.h5: $(1)/dict/shape-dict.h5 $(call stamp,shape_diffusion) | $(BIN)/train-shape
	@mkdir -p $$(@D)
	$$(TIMED) $(LAUNCH) $(BIN)/train-shape $$< -o $$@ $(T) $(call prior_threads,$(TRAIN_SHAPE_FLAGS)) $(TRAIN_SHAPE_FLAGS)

$(1)/priors/motion-prior.h5: $(1)/dict/motion-dict.h5 $(1)/dict/shape-dict.h5 $(call stamp,motion_diffusion) | $(BIN)/train-motion
	@mkdir -p $$(@D)
	$$(TIMED) $(LAUNCH) $(BIN)/train-motion $$< --shape $(1)/dict/shape-dict.h5 -o $$@ $(T) $(call prior_threads,$(TRAIN_MOTION_FLAGS)) $(TRAIN_MOTION_FLAGS)

$(1)/generated.h5: $(1)/priors/shape-prior.h5 $(1)/priors/motion-prior.h5 $(call stamp,sample) | $(BIN)/sample
	$$(TIMED) $(BIN)/sample --shape-prior $(1)/priors/shape-prior.h5 --motion-prior $(1)/priors/motion-prior.h5 \
	  --count $$(SAMPLE_COUNT) --frames $(FRAMES) -o $$@ $(T) $(SAMPLE_FLAGS)

# extract writes a folder; its manifest marks it complete.
$(1)/generated/manifest.tsv: $(1)/generated.h5 $(1)/dict/shape-dict.h5 $(1)/dict/motion-dict.h5 $(call stamp,extract) | $(BIN)/extract
	$$(TIMED) $(BIN)/extract $$< --shape-dict $(1)/dict/shape-dict.h5 --motion-dict $(1)/dict/motion-dict.h5 \
	  -o $$(@D) $(T) $(EXTRACT_FLAGS)

$(1)/metrics.json: $(1)/generated/manifest.tsv $(OUT)/manifest.tsv $(call stamp,evaluate) | $(BIN)/evaluate
	$$(TIMED) $(BIN)/evaluate --generated $(1)/generated --reference $(OUT)/manifest.tsv --split test \
	  --train $(OUT)/manifest.tsv --frames $(FRAMES) -o $$@ --preset $(PRESET) --seed $(SEED) --force \
	  $(if $(filter dnf,$(2)),--train-draws $(TRAIN_DRAWS)) $(EVALUATE_FLAGS)
endef
$(eval $(call variant_chain,$(OUT),dnf))

dicts: $(OUT)/dict/shape-dict.h5 $(OUT)/dict/motion-dict.h5
priors: $(OUT)/priors/shape-prior.h5 $(OUT)/priors/motion-prior.h5
generate: $(OUT)/generated/manifest.tsv

# Ablations (the paper's baselines, docs/pipeline.md): latent = diffusion on the auto-decoder
# codes, decoded by the code-only fields; svd = the fields' truncated SVD without fine-tuning;
# DNF = the pipeline's own run. One table with intervals: OUT/ablation.md and .csv.
ABLATION_VARIANTS := latent svd
$(foreach v,$(ABLATION_VARIANTS),$(eval $(call variant_chain,$(OUT)/ablation/$(v),$(v))))

$(OUT)/ablation.md: $(OUT)/metrics.json $(ABLATION_VARIANTS:%=$(OUT)/ablation/%/metrics.json) | $(BIN)/compare-runs
	$(BIN)/compare-runs latent=$(OUT)/ablation/latent dict-no-ft=$(OUT)/ablation/svd DNF=$(OUT) \
	  -o $@ --csv $(OUT)/ablation.csv --json $(OUT)/ablation.json --force

# `make pipeline` and `make ablation` run in phases (see PRIOR_THREADS above), each with its own -j,
# so that `make -j2` never runs two many-core stages at once: the samples JOBS at a time, the
# dictionaries (the pipeline's, then $(1)) one at a time, the priors (the pipeline's and $(2)) two
# at a time on half the cores, then $(3).
define phased
	@$(MAKE) --no-print-directory -j $(JOBS) samples
	@$(MAKE) --no-print-directory -j 1 dicts $(1)
	@$(MAKE) --no-print-directory -j $(PRIOR_JOBS) priors $(2) $(PRIOR_SPLIT)
	@$(MAKE) --no-print-directory -j 1 $(3)
endef
ABLATION_DICTS := $(foreach v,$(ABLATION_VARIANTS),$(OUT)/ablation/$(v)/dict/shape-dict.h5 $(OUT)/ablation/$(v)/dict/motion-dict.h5)
ABLATION_PRIORS := $(foreach v,$(ABLATION_VARIANTS),$(OUT)/ablation/$(v)/priors/shape-prior.h5 $(OUT)/ablation/$(v)/priors/motion-prior.h5)

ablation: build ## Train and evaluate the baselines beside the pipeline: one table (OUT/ablation.md, .csv)
	$(call phased,$(ABLATION_DICTS),$(ABLATION_PRIORS),$(OUT)/ablation.md)
	@echo
	@cat $(OUT)/ablation.md

metrics: $(OUT)/metrics.json

# ---------------------------------------------------------------------------------------------
# Animate your own mesh with a finished run: `make animate MESH=horse.obj RUN=runs/x PRESET=...`
# fits a shape code for the mesh against the run's frozen shape field, its coefficients against
# the run's frozen dictionary, samples motions for it with the run's motion prior and moves the
# mesh's OWN vertices by the motion field: the result keeps its faces and vertex order.
# Outputs in RUN/animate/NAME/animated/ (.glb, .anime); nothing of the run is remade.
MESH ?=
RUN ?=
ANIMATE_RUN = $(or $(RUN),$(OUT))
ANIMATE_NAME = $(notdir $(basename $(MESH)))
ANIM = $(ANIMATE_RUN)/animate/$(ANIMATE_NAME)
ANIMATE_TIMED = pipelines/stage-time.sh $(ANIM)/stage-times.tsv $@
ifneq ($(strip $(MESH)),)
$(ANIM)/shape.sdf.h5: $(MESH) | $(BIN)/sdf-bake
	@mkdir -p $(@D)
	$(ANIMATE_TIMED) $(BIN)/sdf-bake $< -o $@ $(P) --quiet $(SDF_BAKE_FLAGS)

$(ANIM)/shape-field.h5: $(ANIM)/shape.sdf.h5 $(ANIMATE_RUN)/fields/shape-field.h5 | $(BIN)/fit-shape
	$(ANIMATE_TIMED) $(BIN)/fit-shape --codes-only --field $(ANIMATE_RUN)/fields/shape-field.h5 $< -o $@ $(T) $(FIT_SHAPE_FLAGS)

$(ANIM)/shape-dict.h5: $(ANIM)/shape-field.h5 $(ANIMATE_RUN)/dict/shape-dict.h5 | $(BIN)/svd-compress
	$(ANIMATE_TIMED) $(BIN)/svd-compress --dictionary $(ANIMATE_RUN)/dict/shape-dict.h5 --field $< $(ANIM)/shape.sdf.h5 \
	  -o $@ $(T) $(SVD_SHAPE_FLAGS)

$(ANIM)/generated.h5: $(ANIM)/shape-dict.h5 $(ANIMATE_RUN)/priors/motion-prior.h5 | $(BIN)/sample
	$(ANIMATE_TIMED) $(BIN)/sample --shapes $< --motion-prior $(ANIMATE_RUN)/priors/motion-prior.h5 --frames $(FRAMES) \
	  -o $@ $(T) $(SAMPLE_FLAGS)

$(ANIM)/animated/manifest.tsv: $(ANIM)/generated.h5 $(ANIMATE_RUN)/dict/motion-dict.h5 $(MESH) | $(BIN)/extract
	$(ANIMATE_TIMED) $(BIN)/extract $< --shape-dict $(ANIM)/shape-dict.h5 --motion-dict $(ANIMATE_RUN)/dict/motion-dict.h5 \
	  --mesh $(MESH) --denormalize $(ANIM)/shape.sdf.h5 --no-vdb -o $(@D) $(T) $(EXTRACT_FLAGS)
endif

animate: build ## Animate your own mesh with a finished run's motion prior: MESH=horse.obj RUN=runs/x PRESET=...
	@test -n "$(strip $(MESH))" || { echo "animate: error: give MESH=your-mesh.obj (and RUN=a finished run folder)" >&2; exit 2; }
	@test -f "$(MESH)" || { echo "animate: error: no such mesh: $(MESH)" >&2; exit 3; }
	@for f in fields/shape-field.h5 dict/shape-dict.h5 dict/motion-dict.h5 priors/motion-prior.h5; do \
	  test -f "$(ANIMATE_RUN)/$$f" || { echo "animate: error: $(ANIMATE_RUN) is not a finished run (no $$f)" >&2; exit 3; }; \
	done
	@$(MAKE) --no-print-directory ANIMATING=1 $(ANIM)/animated/manifest.tsv
	@echo "animate: $(ANIM)/animated/ (.glb for Blender/three.js, .anime)"

# Generated animals (first rows) above training animals (last rows), frames across.
PREVIEW_ROWS ?= 4
$(OUT)/preview.png: $(OUT)/generated/manifest.tsv $(OUT)/manifest.tsv | $(BIN)/render
	$(TIMED) $(BIN)/render $$(awk -F'\t' 'NR > 1 {print "$(OUT)/generated/" $$1}' $(OUT)/generated/manifest.tsv | head -n $(PREVIEW_ROWS)) \
	  $$(awk -F'\t' 'NR > 1 && $$6 == "train" {print $$1}' $(OUT)/manifest.tsv | head -n $(PREVIEW_ROWS)) \
	  --frames 0:$(FRAMES):3 -o $@ --force

preview: $(OUT)/preview.png

# The page to look at it all; it reads the loss curves, provenance and stage times as well.
$(OUT)/report/index.html: $(OUT)/metrics.json $(OUT)/preview.png $(OUT)/generated/manifest.tsv $(OUT)/manifest.tsv \
    $(OUT)/priors/shape-prior.h5 $(OUT)/priors/motion-prior.h5 | $(BIN)/report
	$(TIMED) $(BIN)/report $(OUT) -o $(@D) --force --quiet

report: $(OUT)/report/index.html

# Everything the pipeline makes (no build step: `make outputs` on an up-to-date run does nothing).
outputs: $(OUT)/metrics.json $(OUT)/preview.png $(OUT)/report/index.html

pipeline: build ## Full run on your data: DATA=... PRESET=... OUT=... (see docs/pipeline.md)
	$(call phased,,,outputs)
	@echo
	@echo "pipeline: done ($(OUT))"
	@echo "  generated animations: $(OUT)/generated/ (.glb for Blender/three.js, .anime, .vdb)"
	@echo "  preview:              $(OUT)/preview.png (generated rows on top, training rows below)"
	@echo "  metrics:              $(OUT)/metrics.json"
	@echo "  report:               $(OUT)/report/index.html (open it in a browser: 3D animals, metrics, curves)"

demo: ## Install, build, generate the built-in animals and run the whole pipeline into runs/demo/
	@$(MAKE) --no-print-directory pipeline PRESET=demo OUT=runs/demo DATA=

# The stages need the programs (order-only: rebuilding a program does not rerun the stages).
$(BIN)/%:
	@echo "dnf.mk: error: $@ is missing (run make build)" >&2; exit 1
