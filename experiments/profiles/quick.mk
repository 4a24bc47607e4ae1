# The quick reproduction (plain `make`, `make quick`): every step of the full DAG, reduced
# so that it finishes within 15 minutes on 2 cores (measured: README). The reductions (also
# in the README):
#   - 200 000 particles instead of ~4 million; 0.05" maps of 10" (full: 0.02")
#   - 8 dark Gaussians (as full; 5 misfit the 200 000-particle dark map), fit-light with 2 starts
#   - Table 1 mock data unchanged (0.05" pixels, S/N 80)
#   - the pipelines of experiments/profiles/quick-pipelines: the paper's chains (SIE first
#     search, prior passing, the pixelised chain) with the lens centre and most source
#     structure fixed, a 20 x 20 mesh, a round NFW, 15-20 live points, slice sampling
#   - a 3 x 3 subhalo grid over +-1" (0.67" cells) with 10 live points per cell
#   - fits and grids on projection 1 only (both projections' maps, MGE and light fits are
#     made), the smooth and 5e9 datasets; the parametric eBPL fit of both, the parametric
#     decomposed fit of the 5e9 dataset only
#   - parametric sources only: the pixelised eBPL smooth fit of the quick pipelines alone ran
#     over 13 minutes here (the inversion's 4 x 4 sub-grid on the Table 1 image), so the
#     pixelised chain is opt-in (its code paths are covered by the unit tests):
#       make quick RUN_FITS_m5e9="ebpl-parametric decomposed-parametric ebpl-pixelised"
#   - the quick pipelines' likelihood within 2.5" and without sub-grid (full: 3", 2 x 2)
#   - make -j2 (JOBS=2)
RESULTS ?= results/quick
REPORT ?= $(RESULTS)/report.md
GALAXY_OPTIONS := --particles 200000
KAPPA_OPTIONS := --pixel-scale 0.05 --size 200 --outer-pixel-scale 0.5 --outer-size 200
MGE_STARS_OPTIONS := --gaussians auto
MGE_DARK_OPTIONS := --gaussians 8
LIGHT_OPTIONS := --components 3 --starts 2
SIMULATE_SETTINGS := experiments/simulate/table1.json
PIPELINES := experiments/profiles/quick-pipelines
FIT_OPTIONS :=
GRID_CELLS_PER_SIDE := 3
GRID_OPTIONS := --half-extent 1.0 --live-points 10 --baseline-live-points 15 --dlogz 1 --sampler-method slice
REFINE_OPTIONS := --live-points 15 --dlogz 1 --sampler-method slice
RUN_PROJECTIONS := p1
MAP_PROJECTIONS := p1 p2
RUN_DATASETS := smooth m5e9
RUN_FITS := ebpl-parametric
RUN_FITS_m5e9 := ebpl-parametric decomposed-parametric
