# The experiment DAG of He et al. 2022 (DESIGN.md §6, issue 9), included by the Makefile.
#
#   galaxy -> particles -> kappa maps (p1, p2) -> mge-fit stars + dark, fit-light
#     -> datasets {smooth, m5e8, m5e9} x {p1, p2} at the paper's subhalo positions
#     -> fit-smooth {ebpl, decomposed} x {pixelised, parametric}
#     -> grid-search: the no-subhalo baseline, every cell its own target, then --collect
#     -> refine (only where the grid's max Delta lnL > 5, paper §3.2.4)
#     -> compare --claims -> figures (tools/plot) -> report (tools/report)
#
# Every target is a file under $(RESULTS)/<projection>/<dataset>/<model>-<source>/; every rule
# depends on its inputs, its settings (the profile file and the JSON settings it names) and
# its tool binary. Single-file steps write a temporary file and move it into place;
# fit-smooth, grid-search and refine write a folder, each file through a temporary file
# (lib/io/atomic_output.hpp), the rule's target last, so a target that exists is complete.
# .DELETE_ON_ERROR (Makefile) removes the target of a failed recipe.
#
# Every tool call is "$(LAUNCH) scripts/timed.sh TARGET bin/<tool> ...": LAUNCH='srun -n1 -c4'
# sends each step to a Slurm node, where scripts/timed.sh records the step's wall time and
# peak memory in TARGET.time (summarised by `make timings` into $(RESULTS)/timings.md).
#
# Entry points (see the README):
#   make / make quick      PROFILE=quick: the same code paths, reduced (experiments/profiles/quick.mk)
#   make reproduce         PROFILE=full: every experiment of the paper
#   make p1 / make p2      one projection (of PROFILE, default quick)
#   make report            the report of PROFILE (full: paper/report.md)
#   make timings           the step timings of PROFILE
#   make budget            the whole DAG's CPU projected from the steps measured so far
#   make <any target>      e.g. make PROFILE=full results/p1/m5e9/ebpl-pixelised/grid.json
# make -jN runs grid cells, fits and projections in parallel.

PROFILE ?= quick
PROFILE_FILE ?= experiments/profiles/$(PROFILE).mk
include $(PROFILE_FILE)

# Defaults a profile may override.
RESULTS ?= results/$(PROFILE)
SEED ?= 1
THREADS ?= 1
PIPELINES ?= experiments/pipelines
SIMULATE_SETTINGS ?= experiments/simulate/table1.json
GALAXY_MODEL ?= experiments/galaxy.json
# Your own galaxy (DESIGN.md §1.3): PARTICLES=FILE, a PARTICLES table (X, Y, Z [kpc], MASS [Msun],
# TYPE 0 dark matter / 4 stars; tools/convert-eagle makes one from an EAGLE-style snapshot), is
# projected instead of the built-in galaxy, which is then not drawn. Give it its own RESULTS, its
# lines of sight (PROJECTIONS_FILE) and subhalo positions on its arcs (DATASETS_FILE).
PARTICLES ?=
ifneq ($(PARTICLES),)
ifeq ($(wildcard $(PARTICLES)),)
$(error PARTICLES=$(PARTICLES): no such file (a path relative to $(CURDIR)); expected a FITS particle table)
endif
endif
PARTICLES_FILE = $(if $(PARTICLES),$(abspath $(PARTICLES)),$(R)/galaxy/particles.fits)
PROJECTIONS_FILE ?= experiments/projections.json
DATASETS_FILE ?= experiments/datasets.json
PAPER_VALUES ?= $(abspath ../shared/paper/paper-values.json)
REPORT ?= $(RESULTS)/report.md
REFINE_THRESHOLD ?= 5
# Other KMeans meshes on which a pixelised grid's maxima are evaluated again (mesh_noise.json;
# grid-search --mesh-noise): how much its Delta L owes to the one mesh it was fitted on.
MESH_NOISE_SEEDS ?= 50
# Projections whose maps, MGE, light fits and datasets are made (Figs 1-3, 9); the fits,
# grids and refines run on RUN_PROJECTIONS.
MAP_PROJECTIONS ?= $(RUN_PROJECTIONS)

R := $(RESULTS)
# A rule's tool binary: a normal prerequisite (a rebuilt tool reruns its steps), or with
# TOOL_DEPENDENCY=order-only an order-only one: make still brings the tool up to date (it
# relinks it after a commit: the git commit is baked in), but a relinked tool does not rerun
# finished steps. So order-only keeps finished results across commits that change no science;
# the provenance in each output still names the commit that made it.
TOOL_DEPENDENCY ?= normal
T = $(if $(filter order-only,$(TOOL_DEPENDENCY)),| bin/$(1),bin/$(1))
# The prefix of every tool call: the launcher, then the timing wrapper writing $@.time.
RUN = $(LAUNCH) scripts/timed.sh $@
PY = $(LAUNCH) scripts/timed.sh $@ $(PYTHON)
# A temporary name beside the target keeping its extension (tools pick formats by name).
TMP = $(@D)/.tmp.$(@F)
COMMON = --seed $(SEED) --threads $(THREADS) -q

GRID_CELLS := $(shell seq 0 $$(( $(GRID_CELLS_PER_SIDE) * $(GRID_CELLS_PER_SIDE) - 1 )))
# The widths of the macro model's priors in the grid and the refine, passed from the smooth
# fit's posterior: sigma = max(3 sd, PyAutoFit's width modifier of each parameter), as the
# paper's software initialised its subhalo stage (notes/pyautolens.md §7). Empty: the smooth
# fit's own pipeline floors, which leave the slopes, the break radius and the source's core at
# 3 sd (p1/m5e9 eBPL + pixelised: 0.017 for the inner slope against the paper's software's 0.2).
GRID_PRIOR_PASSING ?= experiments/subhalo-prior-passing.json
GRID_ALL_OPTIONS = --cells-per-side $(GRID_CELLS_PER_SIDE) $(if $(GRID_PRIOR_PASSING),--prior-passing $(GRID_PRIOR_PASSING)) $(GRID_OPTIONS)
# Options added for the grids of pixelised fits alone (e.g. the full profile's surrogate
# likelihood); $(call grid_options,SOURCE) and $(call grid_stamps,SOURCE) are a grid's.
GRID_PIXELISED_OPTIONS ?=
grid_options = $(GRID_ALL_OPTIONS)$(if $(filter pixelised,$(1)), $(GRID_PIXELISED_OPTIONS))
grid_stamps = $(STAMP_GRID) $(GRID_PRIOR_PASSING)$(if $(filter pixelised,$(1)), $(STAMP_GRID_PIXELISED))
# Options of the collect step alone (the baseline's repolish): a change re-collects the grids,
# it does not rerun their cells. GRID_PIXELISED_COLLECT_OPTIONS are added for the collects of
# pixelised fits alone (the full profile's second start per cell).
GRID_COLLECT_OPTIONS ?=
GRID_PIXELISED_COLLECT_OPTIONS ?=
collect_options = $(GRID_COLLECT_OPTIONS)$(if $(filter pixelised,$(1)), $(GRID_PIXELISED_COLLECT_OPTIONS))
collect_stamps = $(STAMP_COLLECT)$(if $(filter pixelised,$(1)), $(STAMP_COLLECT_PIXELISED))

# A step depends on its own settings, not on the whole profile file: $(call stamp,NAME,VARS)
# is $(R)/.settings/NAME holding VARS' values, rewritten only when they change (so an edit of
# REFINE_OPTIONS reruns the refines, not the galaxy). A stamp made for the first time is dated
# 1970: the results already there are taken to be of the current settings. The temporary name
# carries the shell's pid, so make runs started side by side in one tree do not collide.
stamp = $(R)/.settings/$(1)$(shell mkdir -p $(R)/.settings && f=$(R)/.settings/$(1) && t=$$f.new.$$$$ && \
  printf '%s\n' $(foreach v,$(2),'$(v)=$($(v))') > $$t && \
  if [ ! -e $$f ]; then touch -d @0 $$t && mv -f $$t $$f; \
  elif cmp -s $$t $$f; then rm -f $$t; else mv -f $$t $$f; fi)
STAMP_GALAXY := $(call stamp,galaxy,GALAXY_OPTIONS SEED)
STAMP_KAPPA := $(call stamp,kappa,KAPPA_OPTIONS SEED)
# The particles a RESULTS folder's maps were made from. With PARTICLES the stamp holds the file's
# absolute path and is dated when it is first made or changes (unlike the settings stamps), so a
# folder that held the built-in galaxy's maps, or another file's, remakes them even from an
# older file. Without PARTICLES, a folder with that stamp holds a run on a user's particles: make
# stops rather than label its maps the built-in galaxy's (or redraw it under them).
PARTICLES_STAMP_FILE = $(R)/.settings/particles
ifneq ($(PARTICLES),)
STAMP_PARTICLES := $(PARTICLES_STAMP_FILE)$(shell mkdir -p $(R)/.settings && f=$(PARTICLES_STAMP_FILE) && t=$$f.new.$$$$ && \
  printf '%s\n' 'PARTICLES=$(abspath $(PARTICLES))' > $$t && if cmp -s $$t $$f; then rm -f $$t; else mv -f $$t $$f; fi)
else ifneq ($(wildcard $(PARTICLES_STAMP_FILE)),)
$(error $(R) holds a run on your own particles ($(shell cat $(PARTICLES_STAMP_FILE))): give PARTICLES= again, or another RESULTS for the built-in galaxy)
endif
STAMP_MGE_STARS := $(call stamp,mge-stars,MGE_STARS_OPTIONS SEED)
STAMP_MGE_DARK := $(call stamp,mge-dark,MGE_DARK_OPTIONS SEED)
STAMP_LIGHT := $(call stamp,light,LIGHT_OPTIONS SEED)
STAMP_SIMULATE := $(call stamp,simulate,SEED)
STAMP_FIT := $(call stamp,fit,FIT_OPTIONS SEED THREADS)
STAMP_GRID := $(call stamp,grid,GRID_ALL_OPTIONS SEED THREADS)
STAMP_GRID_PIXELISED := $(call stamp,grid-pixelised,GRID_PIXELISED_OPTIONS)
STAMP_COLLECT := $(call stamp,collect,GRID_COLLECT_OPTIONS)
STAMP_COLLECT_PIXELISED := $(call stamp,collect-pixelised,GRID_PIXELISED_COLLECT_OPTIONS)
STAMP_REFINE := $(call stamp,refine,REFINE_OPTIONS REFINE_THRESHOLD SEED THREADS)
STAMP_MESH_NOISE := $(call stamp,mesh-noise,MESH_NOISE_SEEDS)
# The shared first search depends on that search alone (and the pipeline's likelihood), not on
# the rest of the eBPL pipeline file, so an edit of the eBPL mass search reruns only its chain.
FIRST_SEARCH_SETTINGS := $(shell $(PYTHON) -c 'import json, sys; p = json.load(open(sys.argv[1])); \
  print(json.dumps({"likelihood": p.get("likelihood"), "search": p["searches"][0]}, sort_keys=True).replace(chr(39), ""))' \
  $(PIPELINES)/parametric-ebpl.json 2>/dev/null)
STAMP_FIRST_SEARCH := $(call stamp,first-search,FIRST_SEARCH_SETTINGS FIT_OPTIONS SEED THREADS)
# The pixelised chains' source pipeline (SLaM; paper §3.2): the searches before the first mass
# search ("mass*"), the same in pixelised-ebpl.json and pixelised-decomposed.json, run once
# per dataset into <p>/<dataset>/pixelised-source/ (fit-smooth --stop-after its last search);
# both pixelised chains copy them (--reuse-from), which runs them once instead of twice. Its settings: the
# pipeline's likelihood, prior passing and those searches.
PIXELISED_SOURCE_LAST := $(shell $(PYTHON) -c 'import json, sys; s = json.load(open(sys.argv[1]))["searches"];   k = next((i for i, x in enumerate(s) if x["name"].startswith("mass")), len(s)); print(s[k - 1]["name"] if k > 0 else "")'   $(PIPELINES)/pixelised-ebpl.json 2>/dev/null)
PIXELISED_SOURCE_SETTINGS := $(shell $(PYTHON) -c 'import json, sys; p = json.load(open(sys.argv[1])); s = p["searches"];   k = next((i for i, x in enumerate(s) if x["name"].startswith("mass")), len(s));   print(json.dumps({"likelihood": p.get("likelihood"), "prior_passing": p.get("prior_passing"), "searches": s[:k]}, sort_keys=True).replace(chr(39), ""))'   $(PIPELINES)/pixelised-ebpl.json 2>/dev/null)
STAMP_PIXELISED_SOURCE := $(call stamp,pixelised-source,PIXELISED_SOURCE_SETTINGS FIT_OPTIONS SEED THREADS)

# Intermediate files (particles, maps, cells) are kept: they are results.
.SECONDARY:

# ---- galaxy and maps -----------------------------------------------------------------
$(R)/galaxy/particles.fits: $(GALAXY_MODEL) $(STAMP_GALAXY) $(call T,galaxy)
	@mkdir -p $(@D)
	$(RUN) bin/galaxy --model $< $(GALAXY_OPTIONS) $(COMMON) -o $(TMP)
	mv -f $(TMP) $@

# kappa.fits and report.json (the measured lens targets) come from one run.
$(R)/%/kappa.fits $(R)/%/report.json &: $(PARTICLES_FILE) $(PROJECTIONS_FILE) $(STAMP_KAPPA) $(STAMP_PARTICLES) $(call T,kappa-map)
	@mkdir -p $(R)/$*
	$(LAUNCH) scripts/timed.sh $(R)/$*/kappa.fits bin/kappa-map $< --projections $(PROJECTIONS_FILE) --projection $* \
	  $(KAPPA_OPTIONS) $(COMMON) --report-file $(R)/$*/.tmp.report.json -o $(R)/$*/.tmp.kappa.fits
	mv -f $(R)/$*/.tmp.report.json $(R)/$*/report.json
	mv -f $(R)/$*/.tmp.kappa.fits $(R)/$*/kappa.fits

$(R)/%/mge-stars.json: $(R)/%/kappa.fits $(STAMP_MGE_STARS) $(call T,mge-fit)
	$(RUN) bin/mge-fit $< --hdu KAPPA_STARS $(MGE_STARS_OPTIONS) $(COMMON) --report $(@D)/.tmp.mge-stars-report.json -o $(TMP)
	mv -f $(@D)/.tmp.mge-stars-report.json $(@D)/mge-stars-report.json
	mv -f $(TMP) $@

$(R)/%/mge-dark.json: $(R)/%/kappa.fits $(STAMP_MGE_DARK) $(call T,mge-fit)
	$(RUN) bin/mge-fit $< --hdu KAPPA_DARK $(MGE_DARK_OPTIONS) $(COMMON) --report $(@D)/.tmp.mge-dark-report.json -o $(TMP)
	mv -f $(@D)/.tmp.mge-dark-report.json $(@D)/mge-dark-report.json
	mv -f $(TMP) $@

# The decomposed model's stellar mass (paper §3.1.2): cored Sersics fitted to the stellar map.
$(R)/%/light.json: $(R)/%/kappa.fits $(STAMP_LIGHT) $(call T,fit-light)
	$(RUN) bin/fit-light $< --hdu KAPPA_STARS $(LIGHT_OPTIONS) $(COMMON) \
	  --residuals $(@D)/.tmp.light-residuals.fits -o $(TMP)
	mv -f $(@D)/.tmp.light-residuals.fits $(@D)/light-residuals.fits
	mv -f $(TMP) $@

# ---- datasets ------------------------------------------------------------------------
# $(R)/<projection>/<dataset>/dataset.fits: Table 1 imaging of the projection's MGE lens
# (stars + dark), the subhalo of experiments/datasets.json; truth.json beside it.
define dataset_rule
$(R)/$(1)/$(2)/dataset.fits $(R)/$(1)/$(2)/truth.json &: $(R)/$(1)/mge-stars.json $(R)/$(1)/mge-dark.json \
    $(SIMULATE_SETTINGS) $(DATASETS_FILE) $(STAMP_SIMULATE) $(call T,simulate)
	@mkdir -p $(R)/$(1)/$(2)
	$(LAUNCH) scripts/timed.sh $(R)/$(1)/$(2)/dataset.fits bin/simulate \
	  --lens $(R)/$(1)/mge-stars.json --lens $(R)/$(1)/mge-dark.json \
	  --settings $(SIMULATE_SETTINGS) --datasets $(DATASETS_FILE) --projection $(1) --dataset $(2) \
	  $(COMMON) --truth $(R)/$(1)/$(2)/.tmp.truth.json -o $(R)/$(1)/$(2)/.tmp.dataset.fits
	mv -f $(R)/$(1)/$(2)/.tmp.truth.json $(R)/$(1)/$(2)/truth.json
	mv -f $(R)/$(1)/$(2)/.tmp.dataset.fits $(R)/$(1)/$(2)/dataset.fits
endef
$(foreach p,$(MAP_PROJECTIONS),$(foreach d,$(RUN_DATASETS),$(eval $(call dataset_rule,$(p),$(d)))))

# ---- smooth fits, grid search, refine ---------------------------------------------------
# The four chains of a dataset start with the same SIE + shear + Sersic search (paper §3.2,
# Appendix A): it runs once, in first-search/, and each chain copies it (--reuse-from) when
# its own first search is identical (model, likelihood, sampler settings, seed), as in the
# shipped pipelines; otherwise the chain runs its own.
define first_search_rule
$(R)/$(1)/$(2)/first-search/source_parametric.json: $(R)/$(1)/$(2)/dataset.fits \
    $(STAMP_FIRST_SEARCH) $(call T,fit-smooth)
	@mkdir -p $$(@D)
	$$(RUN) bin/fit-smooth $$< --model ebpl --source parametric --pipeline $(PIPELINES)/parametric-ebpl.json \
	  --stop-after source_parametric $(FIT_OPTIONS) $(COMMON) -o $$(@D)
endef

define pixelised_source_rule
$(R)/$(1)/$(2)/pixelised-source/$(PIXELISED_SOURCE_LAST).json: $(R)/$(1)/$(2)/dataset.fits \
    $(R)/$(1)/$(2)/first-search/source_parametric.json $(STAMP_PIXELISED_SOURCE) $(call T,fit-smooth)
	@mkdir -p $$(@D)
	$$(RUN) bin/fit-smooth $$< --model ebpl --source pixelised --pipeline $(PIPELINES)/pixelised-ebpl.json \
	  --stop-after $(PIXELISED_SOURCE_LAST) --reuse-from $(R)/$(1)/$(2)/first-search $(FIT_OPTIONS) $(COMMON) -o $$(@D)
endef
pixelised_source = $(if $(filter pixelised,$(1)),$(R)/$(2)/$(3)/pixelised-source/$(PIXELISED_SOURCE_LAST).json)
# The decomposed pixelised mass search takes Psi's, the NFW's and the shear's priors from the
# parametric-source decomposed fit of the same dataset (pixelised-decomposed.json
# "external_priors"; from Table 2's broad priors it ended in a needle NFW far below a good fit).
# $(1) model, $(2) source, $(3) projection, $(4) dataset.
external_priors = $(if $(and $(filter decomposed,$(1)),$(filter pixelised,$(2))),$(call fit_folder,$(3),$(4),decomposed-parametric)/smooth.json)

# $(1) projection, $(2) dataset, $(3) model, $(4) source; $(5) the fit folder.
define fit_rule
$(5)/smooth.json: $(R)/$(1)/$(2)/dataset.fits $(PIPELINES)/$(4)-$(3).json $(R)/$(1)/light.json \
    $(R)/$(1)/$(2)/first-search/source_parametric.json $(call pixelised_source,$(4),$(1),$(2)) \
    $(call external_priors,$(3),$(4),$(1),$(2)) $(STAMP_FIT) $(call T,fit-smooth)
	@mkdir -p $$(@D)
	$$(RUN) bin/fit-smooth $$< --model $(3) --source $(4) --pipeline $(PIPELINES)/$(4)-$(3).json \
	  --stellar $(R)/$(1)/light.json --reuse-from $(R)/$(1)/$(2)/first-search \
	  $(addprefix --external-priors ,$(call external_priors,$(3),$(4),$(1),$(2))) \
	  $(if $(filter pixelised,$(4)),--reuse-from $(R)/$(1)/$(2)/pixelised-source) $(FIT_OPTIONS) $(COMMON) -o $$(@D)

# The no-subhalo refit the cells are measured against (Delta lnL = cell - baseline).
$(5)/baseline.json: $(5)/smooth.json $(call grid_stamps,$(4)) $(call T,grid-search)
	$$(RUN) bin/grid-search $(R)/$(1)/$(2)/dataset.fits $$< --baseline $$(call grid_options,$(4)) $(COMMON) -o $$(@D)

# One target per cell, so that make -jN (or LAUNCH) runs the cells in parallel.
$(5)/cells/%.json: $(5)/baseline.json $(call grid_stamps,$(4)) $(call T,grid-search)
	@mkdir -p $$(@D)
	$$(RUN) bin/grid-search $(R)/$(1)/$(2)/dataset.fits $(5)/smooth.json --cell $$* $$(call grid_options,$(4)) \
	  $(COMMON) -o $(5)

$(5)/grid.json: $$(foreach c,$$(GRID_CELLS),$(5)/cells/$$(c).json) $(call collect_stamps,$(4)) $(call T,grid-search)
	$$(RUN) bin/grid-search $(R)/$(1)/$(2)/dataset.fits $(5)/smooth.json --collect $$(call grid_options,$(4)) \
	  $$(call collect_options,$(4)) $(COMMON) -o $(5)

# refine runs only when the grid's maximum Delta lnL is above 5 (paper §3.2.4); otherwise
# refine.json records that it was skipped and why. The grid's baseline fit sets its positions
# threshold (refine --positions baseline).
$(5)/refine.json: $(5)/grid.json $(5)/baseline.json $(R)/$(1)/$(2)/truth.json $(STAMP_REFINE) $(call T,refine)
	$$(RUN) bin/refine $(R)/$(1)/$(2)/dataset.fits $$< --truth $(R)/$(1)/$(2)/truth.json \
	  --only-if-above $(REFINE_THRESHOLD) $(REFINE_OPTIONS) $(COMMON) -o $$(@D)

# Figures of this fit: Fig. 5 (data, model, residuals of the smooth fit), Fig. 6 (Delta lnL
# map) and Fig. 7 (the refined subhalo's posterior, or a note that refine was skipped).
$(5)/fig5_residuals.png: $(5)/smooth.json tools/plot/fig5_fit_residuals.py
	$$(PY) tools/plot/fig5_fit_residuals.py --data $(R)/$(1)/$(2)/dataset.fits --smooth "$(3)-$(4)=$$<" -o $$(TMP)
	mv -f $$(TMP) $$@

$(5)/fig6_delta_l.png: $(5)/grid.json $(R)/$(1)/$(2)/truth.json tools/plot/fig6_delta_l_map.py
	$$(PY) tools/plot/fig6_delta_l_map.py --grid "$(1) $(2) $(3)-$(4)=$$<" --truth $(R)/$(1)/$(2)/truth.json -o $$(TMP)
	mv -f $$(TMP) $$@

$(5)/fig7_corner.png: $(5)/refine.json $(R)/$(1)/$(2)/truth.json tools/plot/fig7_subhalo_corner.py tools/report/note_figure.py
	if $(PYTHON) -c 'import json,sys; sys.exit(0 if json.load(open(sys.argv[1])).get("skipped") else 1)' $$<; then \
	  $$(PY) tools/report/note_figure.py --refine $$< -o $$(TMP); \
	else \
	  $$(PY) tools/plot/fig7_subhalo_corner.py --samples "$(2)=$(5)/refine_search.samples.fits" \
	    --truth $(R)/$(1)/$(2)/truth.json -o $$(TMP); \
	fi
	mv -f $$(TMP) $$@
endef
# A pixelised grid's Delta L on other brightness meshes (no refit): $(1) projection, $(2)
# dataset, $(3) the fit folder.
define mesh_noise_rule
$(3)/mesh_noise.json: $(3)/grid.json $(STAMP_MESH_NOISE) $(call T,grid-search)
	$$(RUN) bin/grid-search $(R)/$(1)/$(2)/dataset.fits $(3)/smooth.json --mesh-noise $(MESH_NOISE_SEEDS) \
	  $$(call grid_options,pixelised) $(COMMON) -o $(3)
endef
fit_folder = $(R)/$(1)/$(2)/$(3)
# The fits of a dataset: RUN_FITS, or RUN_FITS_<dataset> when the profile sets it.
# decomposed-pixelised brings decomposed-parametric, whose smooth.json gives it its mass priors.
with_prior_fits = $(sort $(1) $(if $(filter decomposed-pixelised,$(1)),decomposed-parametric))
fits_of = $(call with_prior_fits,$(or $(RUN_FITS_$(1)),$(RUN_FITS)))
ALL_FITS = $(call with_prior_fits,$(RUN_FITS) $(foreach d,$(RUN_DATASETS),$(RUN_FITS_$(d))))
$(foreach p,$(RUN_PROJECTIONS),$(foreach d,$(RUN_DATASETS),$(eval $(call first_search_rule,$(p),$(d)))))
$(foreach p,$(RUN_PROJECTIONS),$(foreach d,$(RUN_DATASETS),$(if $(filter %-pixelised,$(call fits_of,$(d))),\
  $(eval $(call pixelised_source_rule,$(p),$(d))))))
$(foreach p,$(RUN_PROJECTIONS),$(foreach d,$(RUN_DATASETS),$(foreach f,$(call fits_of,$(d)),\
  $(eval $(call fit_rule,$(p),$(d),$(word 1,$(subst -, ,$(f))),$(word 2,$(subst -, ,$(f))),$(call fit_folder,$(p),$(d),$(f)))))))
# Only a brightness (KMeans) mesh has seeds to vary: the fits whose pipeline's last search
# has one (not the quick profile's magnification-mesh chain).
last_mesh = $(shell $(PYTHON) -c 'import json, sys; s = json.load(open(sys.argv[1]))["searches"][-1]; \
  print((s.get("model", {}).get("source") or {}).get("mesh", ""))' $(PIPELINES)/pixelised-$(1).json 2>/dev/null)
MESH_NOISE_FITS := $(foreach m,ebpl decomposed,$(if $(filter brightness,$(call last_mesh,$(m))),$(m)-pixelised))
$(foreach p,$(RUN_PROJECTIONS),$(foreach d,$(RUN_DATASETS),$(foreach f,$(filter $(MESH_NOISE_FITS),$(call fits_of,$(d))),\
  $(eval $(call mesh_noise_rule,$(p),$(d),$(call fit_folder,$(p),$(d),$(f)))))))

# ---- figures of the galaxy and datasets (paper Figs 1-4, 9) ------------------------------
FIRST_PROJECTION := $(firstword $(MAP_PROJECTIONS))
IMAGE_DATASET := $(lastword $(RUN_DATASETS))
$(R)/figures/fig1_kappa_profiles.png: $(foreach p,$(MAP_PROJECTIONS),$(R)/$(p)/kappa.fits) tools/plot/fig1_kappa_profiles.py
	@mkdir -p $(@D)
	$(PY) tools/plot/fig1_kappa_profiles.py $(foreach p,$(MAP_PROJECTIONS),--map $(p)=$(R)/$(p)/kappa.fits) -o $(TMP)
	mv -f $(TMP) $@
$(R)/figures/fig2_mge_contours.png: $(R)/$(FIRST_PROJECTION)/mge-stars.json tools/plot/fig2_mge_contours.py
	@mkdir -p $(@D)
	$(PY) tools/plot/fig2_mge_contours.py --map $(R)/$(FIRST_PROJECTION)/kappa.fits --hdu KAPPA_STARS \
	  --mge $< --report $(R)/$(FIRST_PROJECTION)/mge-stars-report.json --label "$(FIRST_PROJECTION), $(PROFILE) profile" -o $(TMP)
	mv -f $(TMP) $@
$(R)/figures/fig3_maps.png: $(foreach p,$(MAP_PROJECTIONS),$(R)/$(p)/kappa.fits $(R)/$(p)/$(IMAGE_DATASET)/dataset.fits) \
    $(DATASETS_FILE) tools/plot/fig3_maps.py
	@mkdir -p $(@D)
	$(PY) tools/plot/fig3_maps.py $(foreach p,$(MAP_PROJECTIONS),--map $(p)=$(R)/$(p)/kappa.fits) \
	  $(foreach p,$(MAP_PROJECTIONS),--image $(p)=$(R)/$(p)/$(IMAGE_DATASET)/dataset.fits) --datasets $(DATASETS_FILE) -o $(TMP)
	mv -f $(TMP) $@
$(R)/figures/fig4_flowchart.png: $(foreach f,$(ALL_FITS),$(PIPELINES)/$(word 2,$(subst -, ,$(f)))-$(word 1,$(subst -, ,$(f))).json) tools/plot/fig4_flowchart.py
	@mkdir -p $(@D)
	$(PY) tools/plot/fig4_flowchart.py $(sort $(filter %.json,$^)) -o $(TMP)
	mv -f $(TMP) $@
$(R)/figures/fig9_light_fits.png: $(foreach p,$(MAP_PROJECTIONS),$(R)/$(p)/light.json) tools/plot/fig9_light_fits.py
	@mkdir -p $(@D)
	$(PY) tools/plot/fig9_light_fits.py $(foreach p,$(MAP_PROJECTIONS),--fit $(R)/$(p)/light-residuals.fits --name "$(p)") \
	  --label "$(PROFILE) profile" -o $(TMP)
	mv -f $(TMP) $@

# ---- the paper's multi-panel figures (Figs 5-8, 10-13, A1-A4) from the per-fit results ----
# A fit's figures in the paper's layout: its Delta L maps with the projections as rows and the
# datasets as columns (each row on its own colour scale; Figs 6, 11, A1, A3), its refined subhalo
# posteriors overlaid per projection for the pixelised fits (Figs 7, 8, 12, 13) and over both
# projections for the parametric ones (A2, A4; the datasets with a subhalo, a skipped refine
# listed as not refined), and the smooth dataset's data, model and residuals per projection for
# the pixelised fits (Figs 5, 10). Only the projections and datasets the profile runs appear.
# key=figure tables; a corner key with a projection overlays that projection's datasets only.
PAPER_DELTA_L_FIGURES ?= ebpl-pixelised=fig6 decomposed-pixelised=fig11 ebpl-parametric=figA1 decomposed-parametric=figA3
PAPER_CORNER_FIGURES ?= ebpl-pixelised_p1=fig7 ebpl-pixelised_p2=fig8 decomposed-pixelised_p1=fig12 \
  decomposed-pixelised_p2=fig13 ebpl-parametric=figA2 decomposed-parametric=figA4
PAPER_RESIDUAL_FIGURES ?= ebpl-pixelised=fig5 decomposed-pixelised=fig10
figure_of = $(patsubst $(1)=%,%,$(filter $(1)=%,$(2)))
SMOOTH_DATASET ?= smooth
datasets_with = $(foreach d,$(RUN_DATASETS),$(if $(filter $(1),$(call fits_of,$(d))),$(d)))
subhalo_datasets_with = $(filter-out $(SMOOTH_DATASET),$(call datasets_with,$(1)))
fit_title = $(subst ebpl,eBPL,$(subst -, + ,$(1))) source
# $(1) fit, $(2) figure name
define paper_delta_l_rule
$(R)/figures/$(2)_delta_l_$(1).png: $(foreach p,$(RUN_PROJECTIONS),$(foreach d,$(call datasets_with,$(1)),\
    $(R)/$(p)/$(d)/$(1)/grid.json $(R)/$(p)/$(d)/truth.json)) tools/plot/fig6_delta_l_map.py
	@mkdir -p $$(@D)
	$$(PY) tools/plot/fig6_delta_l_map.py $(foreach p,$(RUN_PROJECTIONS),$(foreach d,$(call datasets_with,$(1)),\
	  --grid "$(p) $(d)=$(R)/$(p)/$(d)/$(1)/grid.json" --truth $(R)/$(p)/$(d)/truth.json)) \
	  --columns $(words $(call datasets_with,$(1))) --colour-scale row --title "$(patsubst fig%,Fig. %,$(2)): $(call fit_title,$(1))" -o $$(TMP)
	mv -f $$(TMP) $$@
endef
# $(1) fit, $(2) figure name, $(3) projections overlaid
define paper_corner_rule
$(R)/figures/$(2)_corner_$(1).png: $(foreach p,$(3),$(foreach d,$(call subhalo_datasets_with,$(1)),\
    $(R)/$(p)/$(d)/$(1)/refine.json $(R)/$(p)/$(d)/truth.json)) tools/plot/fig7_subhalo_corner.py
	@mkdir -p $$(@D)
	$$(PY) tools/plot/fig7_subhalo_corner.py $(foreach p,$(3),$(foreach d,$(call subhalo_datasets_with,$(1)),\
	  --refine "$(p) $(d)=$(R)/$(p)/$(d)/$(1)/refine.json" --truth $(R)/$(p)/$(d)/truth.json)) \
	  --title "$(patsubst fig%,Fig. %,$(2)): $(call fit_title,$(1))" -o $$(TMP)
	mv -f $$(TMP) $$@
endef
# $(1) fit, $(2) figure name, $(3) dataset
define paper_residual_rule
$(R)/figures/$(2)_residuals_$(1).png: $(foreach p,$(RUN_PROJECTIONS),$(R)/$(p)/$(3)/$(1)/smooth.json) \
    tools/plot/fig5_fit_residuals.py
	@mkdir -p $$(@D)
	$$(PY) tools/plot/fig5_fit_residuals.py --data $(R)/$(firstword $(RUN_PROJECTIONS))/$(3)/dataset.fits \
	  $(foreach p,$(RUN_PROJECTIONS),--smooth "$(p) $(3)=$(R)/$(p)/$(3)/$(1)/smooth.json" \
	    --data-for "$(p) $(3)=$(R)/$(p)/$(3)/dataset.fits") -o $$(TMP)
	mv -f $$(TMP) $$@
endef
PAPER_FIGURES :=
$(foreach f,$(ALL_FITS),$(foreach n,$(call figure_of,$(f),$(PAPER_DELTA_L_FIGURES)),$(if $(call datasets_with,$(f)),\
  $(eval $(call paper_delta_l_rule,$(f),$(n)))$(eval PAPER_FIGURES += $(R)/figures/$(n)_delta_l_$(f).png))))
$(foreach f,$(ALL_FITS),$(if $(call subhalo_datasets_with,$(f)),\
  $(foreach n,$(call figure_of,$(f),$(PAPER_CORNER_FIGURES)),\
    $(eval $(call paper_corner_rule,$(f),$(n),$(RUN_PROJECTIONS)))$(eval PAPER_FIGURES += $(R)/figures/$(n)_corner_$(f).png))\
  $(foreach p,$(RUN_PROJECTIONS),$(foreach n,$(call figure_of,$(f)_$(p),$(PAPER_CORNER_FIGURES)),\
    $(eval $(call paper_corner_rule,$(f),$(n),$(p)))$(eval PAPER_FIGURES += $(R)/figures/$(n)_corner_$(f).png)))))
$(foreach f,$(ALL_FITS),$(if $(filter $(SMOOTH_DATASET),$(call datasets_with,$(f))),\
  $(foreach n,$(call figure_of,$(f),$(PAPER_RESIDUAL_FIGURES)),\
    $(eval $(call paper_residual_rule,$(f),$(n),$(SMOOTH_DATASET)))$(eval PAPER_FIGURES += $(R)/figures/$(n)_residuals_$(f).png))))

# ---- claims, report, timings --------------------------------------------------------------
FIT_FOLDERS := $(foreach p,$(RUN_PROJECTIONS),$(foreach d,$(RUN_DATASETS),$(foreach f,$(call fits_of,$(d)),$(call fit_folder,$(p),$(d),$(f)))))
ALL_REFINES := $(FIT_FOLDERS:%=%/refine.json)
ALL_MESH_NOISE := $(foreach f,$(FIT_FOLDERS),$(if $(filter $(MESH_NOISE_FITS),$(notdir $(f))),$(f)/mesh_noise.json))
FIT_FIGURES := $(foreach f,$(FIT_FOLDERS),$(f)/fig5_residuals.png $(f)/fig6_delta_l.png $(f)/fig7_corner.png)
GALAXY_FIGURES := $(addprefix $(R)/figures/,fig1_kappa_profiles.png fig2_mge_contours.png fig3_maps.png \
                    fig4_flowchart.png fig9_light_fits.png)

# compare --claims reads RESULTS/<pN>/<dataset>/<model>-<source>/{grid,refine}.json.
$(R)/claims.json: $(ALL_REFINES) $(ALL_MESH_NOISE) $(PAPER_VALUES) $(call T,compare)
	$(RUN) bin/compare --claims $(R) $(PAPER_VALUES) -q -o $(R)/.tmp.claims
	mv -f $(R)/.tmp.claims.md $(R)/claims.md
	mv -f $(R)/.tmp.claims.tex $(R)/claims.tex
	mv -f $(R)/.tmp.claims.json $@

$(R)/timings.md: $(R)/claims.json $(FIT_FIGURES) $(GALAXY_FIGURES) $(PAPER_FIGURES) tools/report/timings.py
	$(PYTHON) tools/report/timings.py $(R) --profile $(PROFILE) $(TIMINGS_OPTIONS) -o $(TMP)
	mv -f $(TMP) $@

# Folders under RESULTS that hold no DAG steps (comparison runs, other profiles' results, the
# committed outputs of a from-scratch run in progress).
TIMINGS_EXCLUDE ?= comparison bench quick tiny fresh-run
TIMINGS_OPTIONS = $(addprefix --exclude ,$(TIMINGS_EXCLUDE))

# How far a run of PROFILE is (any time, also beside the running make): the tool steps done
# (their TARGET.time files, outside TIMINGS_EXCLUDE) and the CPU they took, the steps make would
# still run, and the steps running now: those whose temporary time record (.TARGET.time.tmp) or
# timed.sh's 30-second CPU sample (.TARGET.time.partial) is under 2 minutes old, so that a step
# killed at a sitting's end, whose .tmp stays behind until it runs again, is not counted as
# running. make PROFILE=full status
# The steps left are planned with the tools order-only: a dry run cannot see that the always-run
# git-commit header stays the same, so it would plan every tool relinked and every step again.
status:
	@done=$$(find $(R) $(foreach d,$(TIMINGS_EXCLUDE),-path $(R)/$(d) -prune -o) -name '*.time' -print | wc -l); \
	  left=$$($(MAKE) -n --no-print-directory PROFILE=$(PROFILE) TOOL_DEPENDENCY=order-only experiments 2>/dev/null | grep -c 'scripts/timed.sh' || true); \
	  running=$$(find $(R) $(foreach d,$(TIMINGS_EXCLUDE),-path $(R)/$(d) -prune -o) -name '.*.time.tmp' -print | \
	    while read -r tmp; do { find "$$tmp" "$${tmp%.tmp}.partial" -mmin -2 2>/dev/null || true; } | head -1; done | wc -l); \
	  cpu=$$(find $(R) $(foreach d,$(TIMINGS_EXCLUDE),-path $(R)/$(d) -prune -o) -name '*.time' -exec cat {} + 2>/dev/null | \
	    awk '{ for (i = 1; i <= NF; ++i) if ($$i ~ /^cpu_(user|sys)_s=/) { split($$i, kv, "="); s += kv[2] } } END { printf "%.1f", s / 3600 }'); \
	  echo "$(PROFILE) ($(R)): $$done tool steps done ($$cpu CPU h), $$left to run ($$running running now)"

# The whole DAG's CPU projected from the steps measured so far (any time, on partial results):
# make PROFILE=full budget -> results/budget.md.
budget:
	$(PYTHON) tools/report/timings.py $(R) --profile $(PROFILE) $(TIMINGS_OPTIONS) -o $(R)/.tmp.budget.md \
	  --project "$(RUN_PROJECTIONS)" "$(RUN_DATASETS)" "$(RUN_FITS)" $$(( $(GRID_CELLS_PER_SIDE) * $(GRID_CELLS_PER_SIDE) ))
	mv -f $(R)/.tmp.budget.md $(R)/budget.md

# Replays a sample of the committed results with this checkout's tools on this machine and
# diffs each with the file in git (scripts/verify-results.sh: the datasets made again, the
# other inputs from git, each result's recorded command line): by default every parametric
# grid's baseline and best cell (a pixelised fit's need its adapt image, which git does not
# hold). make PROFILE=full verify -> results/verify.md; VERIFY_TARGETS='...' for others.
VERIFY_TARGETS ?= $(shell $(PYTHON) -c 'import glob, json, os, sys; [print(os.path.dirname(g) + "/baseline.json", os.path.dirname(g) + "/cells/%d.json" % json.load(open(g))["max"]["cell"]) for g in sorted(glob.glob(sys.argv[1] + "/p*/*/*-parametric/grid.json"))]' $(R))
verify:
	scripts/verify-results.sh -p $(PROFILE) -j $(JOBS) -o $(R)/verify.md $(VERIFY_TARGETS)

# The same on whatever is finished (a reproduction made in parts): the claims and timings of the
# runs that have their grid, and the report with the others marked not run (any time):
# make PROFILE=full report-partial -> RESULTS/claims-partial.*, timings-partial.md, REPORT_PARTIAL.
REPORT_PARTIAL ?= $(patsubst %.md,%-partial.md,$(REPORT))
report-partial:
	$(LAUNCH) bin/compare --claims $(R) $(PAPER_VALUES) -q -o $(R)/.tmp.claims-partial
	for e in md tex json; do mv -f $(R)/.tmp.claims-partial.$$e $(R)/claims-partial.$$e; done
	$(PYTHON) tools/report/timings.py $(R) --profile $(PROFILE) $(TIMINGS_OPTIONS) -o $(R)/.tmp.timings-partial.md
	mv -f $(R)/.tmp.timings-partial.md $(R)/timings-partial.md
	@mkdir -p $(dir $(REPORT_PARTIAL))
	$(MAKE_REPORT) --partial --claims $(R)/claims-partial.json --timings $(R)/timings-partial.md \
	  -o $(dir $(REPORT_PARTIAL)).tmp.$(notdir $(REPORT_PARTIAL))
	mv -f $(dir $(REPORT_PARTIAL)).tmp.$(notdir $(REPORT_PARTIAL)) $(REPORT_PARTIAL)

# The claims, timings and report made again from what RESULTS holds, running nothing else (after
# a change to compare or tools/report, or on results copied from a finished run elsewhere, whose
# datasets and samples are not here): make PROFILE=full report-again -> RESULTS/claims.*,
# timings.md, REPORT. The figures must be there already.
report-again:
	$(LAUNCH) bin/compare --claims $(R) $(PAPER_VALUES) -q -o $(R)/.tmp.claims
	for e in md tex json; do mv -f $(R)/.tmp.claims.$$e $(R)/claims.$$e; done
	$(PYTHON) tools/report/timings.py $(R) --profile $(PROFILE) $(TIMINGS_OPTIONS) -o $(R)/.tmp.timings.md
	mv -f $(R)/.tmp.timings.md $(R)/timings.md
	@mkdir -p $(dir $(REPORT))
	$(MAKE_REPORT) -o $(dir $(REPORT)).tmp.$(notdir $(REPORT))
	mv -f $(dir $(REPORT)).tmp.$(notdir $(REPORT)) $(REPORT)

# The sampler's calibration on injections (make bench's scripts/injection-coverage.sh runs, in the
# repository's results/bench): the report's "posterior widths" note, when the file is there.
INJECTION_COVERAGE ?= results/bench/injection-coverage.jsonl
INJECTION_COVERAGE_OPTION = $(if $(wildcard $(INJECTION_COVERAGE)),--coverage $(INJECTION_COVERAGE))
# tools/report/make_report.py on RESULTS with every run, figure and setting of PROFILE.
MAKE_REPORT = $(PYTHON) tools/report/make_report.py --results $(R) --profile $(PROFILE) --profile-file $(PROFILE_FILE) \
  --paper-values $(PAPER_VALUES) --pipelines $(PIPELINES) --simulate-settings $(SIMULATE_SETTINGS) \
  --projections-file $(PROJECTIONS_FILE) --datasets-file $(DATASETS_FILE) $(if $(PARTICLES),--particles $(abspath $(PARTICLES))) \
  $(foreach f,$(FIT_FOLDERS),--run $(patsubst $(R)/%,%,$(f))) $(foreach p,$(MAP_PROJECTIONS),--map-projection $(p)) \
  $(foreach f,$(PAPER_FIGURES),--paper-figure $(patsubst $(R)/%,%,$(f))) $(INJECTION_COVERAGE_OPTION)

# The report: every number read from $(R) by tools/report/make_report.py, never typed.
$(REPORT): $(R)/claims.json $(R)/timings.md $(FIT_FIGURES) $(GALAXY_FIGURES) $(PAPER_FIGURES) tools/report/make_report.py \
    $(wildcard $(INJECTION_COVERAGE)) $(PROFILE_FILE) $(PAPER_VALUES) $(DATASETS_FILE) $(foreach f,$(ALL_FITS),$(PIPELINES)/$(word 2,$(subst -, ,$(f)))-$(word 1,$(subst -, ,$(f))).json)
	@mkdir -p $(@D)
	$(MAKE_REPORT) -o $(TMP)
	mv -f $(TMP) $@

.PHONY: experiments quick reproduce p1 p2 report timings claims figures paper-figures budget report-partial report-again verify status
# Everything of PROFILE.
experiments: $(REPORT)
claims: $(R)/claims.json
figures: $(FIT_FIGURES) $(GALAXY_FIGURES) $(PAPER_FIGURES)
# The paper's multi-panel figures alone (from finished grids and refines).
paper-figures: $(PAPER_FIGURES)
timings: $(R)/timings.md
report: $(REPORT)

# One projection: its fits, grids, refines and figures.
p1 p2:
	$(MAKE) PROFILE=$(PROFILE) RUN_PROJECTIONS=$@ \
	  $(foreach d,$(RUN_DATASETS),$(foreach f,$(call fits_of,$(d)),$(foreach t,refine.json fig5_residuals.png fig6_delta_l.png fig7_corner.png \
	    $(if $(filter $(MESH_NOISE_FITS),$(f)),mesh_noise.json),$(R)/$@/$(d)/$(f)/$(t))))

# The quick run uses both cores by default (JOBS=2); the full one as many as make -j gives.
JOBS ?= 2
quick:
	$(MAKE) -j$(JOBS) PROFILE=quick experiments

reproduce:
	$(MAKE) PROFILE=full experiments

# A profile setting as the DAG uses it, for scripts that rerun one step outside the DAG
# (results/comparison/*/run.sh): make -s PROFILE=full print-GRID_ALL_OPTIONS
print-%:
	@echo '$($*)'
