# The quick reproduction (plain `make`, `make quick`): every step of the full DAG, reduced
# so that it finishes within 15 minutes on 2 cores (measured: README). The reductions (also
# in the README):
#   - 200 000 particles instead of ~4 million; 0.05" maps of 10" (full: 0.02")
#   - 8 dark Gaussians (as full; 5 misfit the 200 000-particle dark map), fit-light with 2 starts
#   - Table 1 mock data unchanged (0.05" pixels, S/N 80)
#   - the pipelines of experiments/profiles/quick-pipelines: the paper's chains (SIE first
#     search, prior passing, the pixelised chain) with the lens centre and most source
#     structure fixed, a 20 x 20 mesh, a round NFW, 15-20 live points, slice sampling
#   - a 3 x 3 subhalo grid over +-1" (0.67" cells), each cell maximised as the full profile's
#     (--cell-search optimise, BOBYQA; a pixelised fit's cells on the Delaunay surrogate of
#     its mesh, then polished on its own likelihood) with 50 screened subhaloes instead of 200
#     and 1000-call polishes instead of 3000 (the surrogate's last polish 500 instead of 1500,
#     the collect's repolish of each pixelised cell from the baseline 500 instead of 3000)
#   - fits and grids on projection 1 only (both projections' maps, MGE and light fits are
#     made), the smooth and 5e9 datasets; the parametric eBPL fit of both, the parametric
#     decomposed fit and the pixelised eBPL fit of the 5e9 dataset only
#   - refines at 15 live points (full: 50), 1000-call polishes (full: 5000)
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
GRID_OPTIONS := --half-extent 1.0 --cell-search optimise --polish-method bobyqa --polish-calls 1000 \
                --optimise-screen-draws 50 --live-points 10 --baseline-live-points 15 --dlogz 1 \
                --sampler-method slice
GRID_OPTIONS_NESTED := --half-extent 1.0 --live-points 10 --baseline-live-points 15 --dlogz 1 \
                       --sampler-method slice
GRID_PIXELISED_OPTIONS := --surrogate-interpolation delaunay --surrogate-polish-calls 500 \
                          --optimise-macro-step 0.02 --optimise-polish-starts 1
GRID_COLLECT_OPTIONS := --repolish-cells 9 --repolish-above -1e300
GRID_PIXELISED_COLLECT_OPTIONS := --repolish-cells-from-baseline 500
REFINE_OPTIONS := --live-points 15 --dlogz 1 --sampler-method slice --slices-per-dimension 1 \
                  --polish-calls 1000 --polish-method bobyqa
RUN_PROJECTIONS := p1
MAP_PROJECTIONS := p1 p2
RUN_DATASETS := smooth m5e9
RUN_FITS := ebpl-parametric
RUN_FITS_m5e9 := ebpl-parametric decomposed-parametric ebpl-pixelised
