// grid-search and refine (paper §3.2.4; issue 8): the baseline refit of the smooth model,
// one search per grid cell with an NFW subhalo confined to the cell, the Delta L and
// Delta ln Z maps, and the refinement of the best cell with a Gaussian position prior.
// Every cell is its own search (and file), so Make or a cluster runs cells in parallel and a
// killed cell resumes from its checkpoint.
//
// The second-subhalo search (paper §5.2.2, "a candidate subhalo detection should be ...
// followed up with a second subhalo search which includes the first subhalo in the model"):
// the same grid over a base model that is the refine search's model (macro model + the first
// subhalo) with every prior passed from the refine posterior; its baseline is that model, so
// Delta L measures what a second subhalo adds beyond the first.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "io/json.hpp"
#include "pipeline/search.hpp"
#include "pipeline/subhalo_grid.hpp"

namespace sublens::pipeline {

inline constexpr const char* kGridSchema = "sublens/grid";
inline constexpr const char* kRefineSchema = "sublens/refine";

struct SubhaloSearchSettings {
  GridSpec grid;
  int cell_live_points = 50;        // PyAutoLens SLaM: 50 per cell
  int baseline_live_points = 100;   // the no-subhalo refit
  int refine_live_points = 100;
  double dlogz = 0.5;
  int slices = 5;                // slice moves per new point (0: the sampler's max(5, 2d))
  std::string method = "slice";  // sampler proposal method ("auto" stalled at few live points)
  int polish_calls = 0;          // Nelder-Mead calls polishing each search's best point (0: none)
  double slices_per_dimension = 0.0;  // > 0: round(this * free parameters) slices (overrides slices)
  int ensemble_steps = 0;  // > 0: refine's posterior refined by an ensemble (SearchSampling::ensemble_steps)
  // With polish_calls > 0, collecting the grid also polishes the baseline (no subhalo) from the
  // macro models of up to repolish_cells cells whose Delta L exceeds repolish_above, best
  // first: a cell whose subhalo adds nothing but whose polish went further than the
  // baseline's would otherwise count as a detection (full-size p1/smooth eBPL: +151 nats in a
  // cell whose subhalo had 1.8e7 Msun).
  int repolish_cells = 3;
  double repolish_above = 5.0;
  // > 0: the collect then also polishes every cell (this many calls) from the best baseline
  // point found, with the cell's own best subhalo added, and keeps the better of that and the
  // cell's own maximum: the baseline has had up to 1 + repolish_cells starts, a cell one, and
  // on the rough nearest-cell likelihood one start can end tens of nats short (p2/m5e9
  // decomposed + pixelised: the true subhalo's cell 15.6 below the repolished baseline).
  int repolish_cells_from_baseline_calls = 0;
  double refine_position_sigma = 0.5;  // arcsec (paper)
  // The refine's macro-model priors: "cell" (the smooth fit's passed priors, recentred on the
  // start cell's maximum-likelihood macro model) or "smooth" (as passed from the smooth fit).
  std::string refine_macro_priors = "cell";
  // >= 0: the refine starts from this cell's best subhalo instead of the grid's maximum (a
  // diagnostic: does the likelihood support a subhalo where the grid's cell found none?).
  int refine_from_cell = -1;
  // The refine's positions threshold (model/positions.hpp, the paper's software's
  // SettingsLens positions_threshold): "baseline" sets it from the grid's baseline fit
  // (baseline.json beside grid.json: the multiple images of its source's brightest point,
  // threshold max(3 x their traced separation, refine_positions_minimum_threshold)); "none".
  // Without it 50 live points from the subhalo stage's wide priors fall into a demagnified
  // solution (Maresca et al. 2021; results/comparison/wide-priors).
  std::string refine_positions = "baseline";
  double refine_positions_minimum_threshold = 0.2;  // arcsec (PyAutoLens minimum_threshold)
  // "nested" (the paper's: each cell and the baseline sampled with nested sampling, then
  // polished) or "optimise": no sampler, the polish (polish_method, polish_calls per start)
  // from the smooth fit's maximum-likelihood macro model with the subhalo at the cell's centre
  // and log10 m200 at each of optimise_log10_masses (the baseline: from the smooth fit's
  // maximum). Delta L needs only the maxima; the cells then have no evidence (Delta ln Z null).
  std::string cell_search = "nested";
  std::vector<double> optimise_log10_masses = {8.0, 9.0, 10.0};
  // Optimised cells first screen this many subhaloes drawn from the cell's priors (position in
  // the cell, log-uniform m200) on the smooth macro model, and polish from the best
  // optimise_log10_masses.size() of those and the centre starts together.
  int optimise_screen_draws = 200;
  // > 0: the optimised cells polish only the best this many of the screened draws and the
  // centre starts (0: as many as optimise_log10_masses).
  int optimise_polish_starts = 0;
  // > 0: the optimised searches' first step in the unit cube for every macro-model parameter
  // (0: twice the smooth fit's posterior sd). A heavy subhalo moves the macro model by tens of
  // those sd (p1/m5e9 eBPL + pixelised: the Einstein radius by 124 sd in the refine), which a
  // local search on the nearest-cell likelihood does not travel from sd-sized first steps.
  double optimise_macro_step = 0.0;
  // Non-empty: the optimised baseline and cells search on this surrogate of a pixelised source
  // (source keys, e.g. {"interpolation": "delaunay"}), then polish the surrogate's best point
  // on the grid's own likelihood with surrogate_polish_calls calls (SearchSampling).
  io::Json surrogate_source = io::Json::object();
  int surrogate_polish_calls = 0;
  std::string polish_method = "nelder_mead";
  io::Json likelihood;                 // overrides of the smooth result's likelihood settings
  // Keys set on the macro model's source after the priors are passed (e.g. {"interpolation":
  // "delaunay"}: the cells and baseline on the continuous Delaunay likelihood of the smooth
  // fit's mesh instead of its nearest-cell one); empty: the smooth fit's source as it was.
  io::Json source_overrides = io::Json::object();
  // Non-null: the prior passing from the smooth fit's posterior to the grid's (and so the
  // refine's) macro model, instead of the smooth fit's own settings (a "sublens/prior-passing"
  // document, grid-search --prior-passing): PyAutoFit's width modifiers for every parameter
  // of the subhalo stage, where the smooth chains' pipelines give floors only for some.
  io::Json prior_passing;
};

// What a grid search adds its subhalo to, checked against the dataset and the grid.
struct GridBase {
  io::Json model;                        // macro model, priors passed (+ earlier subhaloes)
  model::LikelihoodSettings likelihood;  // the smooth result's, with the overrides
  std::string subhalo_name;              // the grid's subhalo: "subhalo", "subhalo_2", ...
  std::string smooth_file;
  io::Json prior_passing;                // the prior-passing settings used, as written
  io::Json first_subhalo;                // null, or where the earlier subhalo came from
  // A pixelised smooth fit's adapt image (the brightness mesh and adaptive regularisation of
  // every cell are rebuilt from it, as the last smooth search's); none for parametric sources.
  std::optional<AdaptImage> adapt;
  // The smooth (or refine) search's maximum-likelihood point (name -> value) and posterior:
  // where the optimised cells start.
  io::Json start = io::Json::object();
  io::Json start_posterior = io::Json::object();
};

// The macro model with every prior passed from the smooth result (Gaussian at the median,
// sigma = max(3 sigma, floor), original limits), as the paper's subhalo pipeline.
io::Json macro_model(const io::JsonNode& smooth, const PriorPassingSettings& passing);
// The likelihood settings of the smooth result.
model::LikelihoodSettings smooth_likelihood(const io::JsonNode& smooth, const io::Json& overrides);

// Checks the inputs before anything runs (no output on bad input): the smooth result's schema
// and dataset checksum, the grid (non-empty, inside the image), and with `first_subhalo` (a
// refine.json) its schema, dataset, that it was not skipped and that it carries its search's
// model and posterior. DataError naming the file and field otherwise.
GridBase grid_base(const io::JsonNode& smooth, const io::JsonNode* first_subhalo,
                   const SubhaloSearchSettings& settings, const DatasetRef& dataset);

io::Json run_baseline(const GridBase& base, const SubhaloSearchSettings& settings, const DatasetRef& dataset,
                      const RunOptions& options, const std::string& directory, const io::Provenance& provenance);
io::Json run_cell(const GridBase& base, int cell, const SubhaloSearchSettings& settings, const DatasetRef& dataset,
                  const RunOptions& options, const std::string& directory, const io::Provenance& provenance);
// Assembles DIR/grid.json and DIR/grid.fits from DIR/baseline.json and DIR/cells/<k>.json,
// the baseline's maximum first polished from the best cells (repolish_cells above).
// The per-cell summaries use the keys "subhalo.centre_x", "subhalo.centre_y",
// "subhalo.log10_m200" for the grid's subhalo whatever its model name ("subhalo_name").
io::Json collect_grid(const GridBase& base, const SubhaloSearchSettings& settings, const DatasetRef& dataset,
                      const std::string& directory, const io::Provenance& provenance);

// The mesh noise of a collected pixelised grid (paper §4.1: the Voronoi source pixels make
// the likelihood rough in the mass parameters; Etherington et al. 2022 measure that noise by
// re-evaluating a fit with other KMeans seeds). The grid's baseline maximum and every cell's
// maximum (as collect_grid chose them) are evaluated again on `seeds` other brightness meshes
// (the source's kmeans_seed + 1 .. + seeds; same adapt image, regularisation and points, no
// refit) and on the grid's own mesh, which must give back the collected maxima (recorded as
// "own_mesh_max_abs_difference"). Writes DIR/mesh_noise.json: per seed the baseline ln L and
// every cell's Delta L, per cell their mean and sd, and per seed the grid's max Delta L, with
// the fraction of meshes on which it exceeds 5 and 10 (the paper's thresholds). DataError when
// the grid's source has no brightness mesh (nothing to re-seed). `progress` (may be empty)
// hears one line per seed.
io::Json grid_mesh_noise(const GridBase& base, const SubhaloSearchSettings& settings, const DatasetRef& dataset,
                         const std::string& directory, int seeds, const io::Provenance& provenance,
                         const std::function<void(const std::string&)>& progress = {});

// The grid entry the refine starts from: the grid's "max", or cells[refine_from_cell]
// (InputError naming the grid file when there is no such cell).
io::JsonNode refine_start_cell(const io::JsonNode& grid, const SubhaloSearchSettings& settings);

// The cell result (cells/<k>.json beside the grid) the refine reads for its start cell's
// lens when its priors come from the cell (refine_macro_priors "cell") and the collect did
// not keep the cell's second start; none otherwise. The tool records it as an input.
std::optional<std::string> refine_cell_input(const io::JsonNode& grid, const SubhaloSearchSettings& settings);

// The baseline result (baseline.json beside the grid) whose fit sets the refine's positions
// threshold (refine_positions "baseline"); none otherwise. The tool records it as an input.
std::optional<std::string> refine_baseline_input(const io::JsonNode& grid, const SubhaloSearchSettings& settings);
// That baseline, read and checked: for this dataset, of the grid's macro model, and the very file
// the grid was collected from (the sha256 its provenance records); DataError / InputError naming
// it otherwise. Null when the refine sets no positions threshold. The tool calls it before its
// output folder is made; run_refine reads it again.
io::Json read_refine_baseline(const io::JsonNode& grid, const SubhaloSearchSettings& settings, const DatasetRef& dataset);

// The refine stage: the macro model + a subhalo with a Gaussian position prior at the best
// cell's maximum-likelihood position; with `truth`, whether the true subhalo nearest the
// refined position (any nfw_m200 of the truth model named "subhalo*") lies inside the 68% and
// 99% intervals and the mass bias factor 10^(median log10 m200 - true). refine.json also
// carries the search's model and full posterior, which a second-subhalo grid passes on.
// Its delta_log_likelihood is against the better of the grid's baseline and the baseline
// polished (polish_calls; 0: evaluated only) from the refine's maximum-likelihood lens with
// the subhalo dropped ("baseline" records both; delta_log_likelihood_grid_baseline the first).
io::Json run_refine(const io::JsonNode& grid, const SubhaloSearchSettings& settings, const DatasetRef& dataset,
                    const io::JsonNode* truth, const RunOptions& options, const std::string& directory,
                    const io::Provenance& provenance);

// log10 of the m200 posterior summary: quantiles map through the monotonic log.
io::Json log10_mass_summary(const io::Json& m200_entry);

}  // namespace sublens::pipeline
