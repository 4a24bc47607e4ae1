# The tiny profile (tests/e2e/dag_tiny.sh): the whole DAG through the real tools in about
# three minutes on one core, diffed against tests/reference/dag/. Reductions: 200 000
# particles, 0.05" 100 x 100 maps, fixed Gaussian counts, a 0.1" 40 x 40 image
# (tests/reference/dag/simulate.json), the tiny pipelines of tests/reference/dag/pipelines
# (few free parameters, 10-15 live points, slice sampling, a round NFW), a 3 x 3 grid of 10
# live points, projection 1 only, the smooth and 5e9 datasets, parametric sources only: a
# pixelised cell costs ~10 s even at this size (the inversion's 4 x 4 sub-grid), so the
# pixelised chain runs in the quick profile and in its own unit tests, not here.
RESULTS ?= results/tiny
REPORT ?= $(RESULTS)/report.md
GALAXY_OPTIONS := --particles 200000
KAPPA_OPTIONS := --pixel-scale 0.05 --size 100 --outer-pixel-scale 0.5 --outer-size 100
MGE_STARS_OPTIONS := --gaussians 10
MGE_DARK_OPTIONS := --gaussians 5
LIGHT_OPTIONS := --components 3 --starts 1
SIMULATE_SETTINGS := tests/reference/dag/simulate.json
PIPELINES := tests/reference/dag/pipelines
FIT_OPTIONS :=
GRID_CELLS_PER_SIDE := 3
GRID_OPTIONS := --half-extent 1.0 --live-points 10 --baseline-live-points 15 --dlogz 2 --sampler-method slice
# The smooth fits' own (narrow) prior floors: with the paper's widths (experiments/
# subhalo-prior-passing.json) cells of 10 live points end far below the 15-point baseline
# (max Delta L -223 on p1/m5e9 eBPL), and the tiny run would refine nothing. The option itself
# is tested by tests/e2e/grid_search.sh.
GRID_PRIOR_PASSING :=
REFINE_OPTIONS := --live-points 10 --dlogz 2 --sampler-method slice
RUN_PROJECTIONS := p1
MAP_PROJECTIONS := p1
RUN_DATASETS := smooth m5e9
RUN_FITS := ebpl-parametric decomposed-parametric
