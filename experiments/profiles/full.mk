# The full reproduction (make reproduce): the paper's settings (He et al. 2022 §2-§3).
# Particles at the model's particle masses (the paper's resolution: 8.3e4 Msun dark matter,
# 1.07e5 Msun stars; about 4 million particles inside the refinement radii), 0.02" maps of
# 10" with a 0.5" wide grid for the MGE to 50", Table 1 mock data, the paper's pipelines
# (experiments/pipelines), a 5 x 5 grid over +-1" (0.4" cells), both projections, the
# three datasets and the four model x source fits. The report goes to paper/report.md.
RESULTS ?= results
REPORT ?= paper/report.md
GALAXY_OPTIONS :=
KAPPA_OPTIONS := --outer-pixel-scale 0.5 --outer-size 200
MGE_STARS_OPTIONS := --gaussians auto
MGE_DARK_OPTIONS := --gaussians 8
LIGHT_OPTIONS := --components 3
SIMULATE_SETTINGS := experiments/simulate/table1.json
PIPELINES := experiments/pipelines
FIT_OPTIONS :=
GRID_CELLS_PER_SIDE := 5
# The grid's cells and baseline are maximised, not sampled (grid-search --cell-search optimise;
# the paper's software ran a 50-live-point nested search per cell: GRID_OPTIONS_NESTED below):
# Delta L is a difference of maxima, and at 50 live points in 21 parameters the sampler's best
# fell 10-220 nats short of them, so every cell's Delta L came from its 5000-call Nelder-Mead
# polish, most of them unconverged. Each cell now screens 200 subhaloes drawn from its priors
# on the smooth macro model and runs BOBYQA (3000 calls) from the best three of those and of
# the cell's centre at log10 m200 8, 9, 10; the baseline from the smooth fit's maximum.
# Measured on the full-size p1/smooth grids (results/comparison/nested-cells/README.md): eBPL,
# the optimised cells' maxima higher than the sampled-and-polished ones' in 22 of 25 cells
# (median +1.8 nats), 0.03-6.7 lower in 3, max Delta L 231.3 against 214.5 in the neighbouring
# cell, 5.9x fewer calls (4.4 CPU minutes for the grid; the nested cells' CPU was not recorded, their median wall was 183 s a cell); decomposed, 14 of 22 higher
# but 6 lower by 1-18 nats (cells whose optimum lies far from the smooth macro model), max
# Delta L 73.4 against 72.4. The verdicts agree; weaker cells are lower bounds. The cells
# have no evidence (Delta ln Z).
# For the paper's nested cells: make PROFILE=full GRID_OPTIONS='$(GRID_OPTIONS_NESTED)' ...
GRID_OPTIONS := --half-extent 1.0 --cell-search optimise --polish-method bobyqa --polish-calls 3000 \
                --live-points 50 --baseline-live-points 100
GRID_OPTIONS_NESTED := --half-extent 1.0 --live-points 50 --baseline-live-points 100 --polish-calls 5000
# Pixelised grids search each cell and the baseline on a surrogate, the Delaunay interpolation
# of the smooth fit's mesh (continuous in the mass parameters), with first macro-model steps of
# 0.02 of the unit cube, from the best of the screened starts; the surrogate's best point is
# then polished on the nearest-cell likelihood (1500 calls), whose ln L the cell reports. On the
# nearest-cell likelihood alone, a local search from steps of twice the smooth posterior's sd
# (the nearest-cell posteriors are patchy and narrow: 8e-5" in the Einstein radius) does not
# move the macro model the tens of sd a heavy subhalo needs: p1/m5e9 eBPL, cell 19 read 29.7
# (the grid's maximum) against the refine's 255.5. With the surrogate: 163.4
# (results/comparison/surrogate-cells/README.md).
GRID_PIXELISED_OPTIONS := --surrogate-interpolation delaunay --surrogate-polish-calls 1500 \
                          --optimise-macro-step 0.02 --optimise-polish-starts 1
# The collect polishes the baseline (no subhalo) again from every cell's macro model, so the
# baseline has as many starts as the grid has cells: on the nearest-cell likelihood the
# 25 repolishes of p1/smooth eBPL-pixelised ended 34 nats apart (-7 to +27 over the baseline
# search), and max Delta L was 9.7 with all 25 against 12.8 with the best three cells' and the
# macro-model ones (results/comparison/baseline-starts/). ~170 CPU s a pixelised grid.
GRID_COLLECT_OPTIONS := --repolish-cells 25 --repolish-above -1e300
# ... and, for pixelised fits, polishes every cell a second time from the best baseline point
# with the cell's own best subhalo added, keeping the better maximum: the baseline has had 26
# starts and a cell one, and on the rough pixelised likelihood 10-24 of a grid's 25 cells ended
# more than 1 nat below the baseline (down to -63), which a cell that can shrink its subhalo
# to nothing never is at its maximum. The second start raised single cells by up to 69 nats
# and changed 4 of 11 verdicts (results/comparison/cell-repolish/). ~350 CPU s a pixelised
# collect (145-160 without). The parametric cells end within 1 nat of the baseline already.
GRID_PIXELISED_COLLECT_OPTIONS := --repolish-cells-from-baseline 3000
# Refine reports the subhalo's posterior, so it samples, with one slice per free parameter (5
# slices left the smooth fits' intervals too narrow: scripts/injection-recovery.sh), and
# polishes its maximum with BOBYQA. Its lens (and parametric source) priors are the smooth
# fit's passed ones centred on the start cell's maximum (refine --macro-priors cell, the
# default since 2026-12-23: the paper's software took them "from the grid result").
# 50 live points, where the paper's software refined at 100: on the p1/m5e9 eBPL + pixelised
# scratch grid of the wide priors, 100 live points took 2.2x the calls (427 143 against 194 502)
# for the same answer (ΔlnL 204.4 against 205.8, log10 m200 9.95 against 9.97, the truth outside
# 99% in both), and on p1/m5e9 eBPL + parametric 3.6x for 0.06 dex
# (results/comparison/wide-priors/README.md, results/comparison/refine-live-points/).
REFINE_OPTIONS := --live-points 50 --slices-per-dimension 1 --polish-calls 5000 --polish-method bobyqa
RUN_PROJECTIONS := p1 p2
MAP_PROJECTIONS := p1 p2
RUN_DATASETS := smooth m5e8 m5e9
RUN_FITS := ebpl-pixelised ebpl-parametric decomposed-pixelised decomposed-parametric
