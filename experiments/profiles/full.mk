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
# Every grid and refine search polishes its maximum ln L (Nelder-Mead, 5000 calls, ~8% more
# calls): Delta L is a difference of maxima, and the sampler's best falls well short of them
# here (a full-size cell of p1/smooth/ebpl-parametric at the paper's 50 live points: +38.6
# nats from a 3000-call polish, moving its Delta L from -24.5 to +14.1 against the unpolished
# baseline). The paper's software used the sampler's best; set --polish-calls 0 for that.
GRID_OPTIONS := --half-extent 1.0 --live-points 50 --baseline-live-points 100 --polish-calls 5000
# Refine reports the subhalo's posterior, so it slices once per free parameter (5 slices left
# the smooth fits' intervals too narrow: scripts/injection-recovery.sh); the cells need only
# their maximum, which the polish gives, and keep 5 slices.
REFINE_OPTIONS := --live-points 50 --slices-per-dimension 1 --polish-calls 5000
RUN_PROJECTIONS := p1 p2
MAP_PROJECTIONS := p1 p2
RUN_DATASETS := smooth m5e8 m5e9
RUN_FITS := ebpl-pixelised ebpl-parametric decomposed-pixelised decomposed-parametric
