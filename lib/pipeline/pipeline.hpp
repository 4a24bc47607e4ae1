// A pipeline file ("sublens/pipeline" v1, experiments/pipelines/*.json): the chain of searches
// of paper §3.2 / Appendix A. Each search names its model (priors inline), where its priors
// come from ("priors_from": an earlier search; Gaussian prior passing), which parameters are
// fixed at the previous maximum-likelihood values ("fix") or keep their own priors ("fresh"),
// and its sampler settings (live points as the paper's software, notes/pyautolens.md §7).
#pragma once

#include <string>
#include <vector>

#include "io/json.hpp"
#include "pipeline/prior_passing.hpp"

namespace sublens::pipeline {

struct SearchSampling {
  int live_points = 50;
  double dlogz = 0.5;
  int max_calls = 0;  // 0: no limit
  // Slice moves per new point (0: the sampler's default, max(5, 2d)) and the proposal
  // method ("auto", "uniform", "slice"); the lens searches use a few slices, as the paper's
  // software used dynesty with walks = slices = 5 (notes/pyautolens.md §7).
  int slices = 0;
  // "slice" by default: the hybrid "auto" switched to uniform draws that stalled on lens
  // searches at few live points (a 12-parameter cell at 10 live points: 876k calls by
  // iteration 203), and "walk" (5 steps) missed the false-positive subhalo that slicing found
  // in a grid cell (Delta ln L +1 against +35).
  std::string method = "slice";
  // Nelder-Mead calls polishing the best point after sampling (0: none; the result then has
  // "polish" and its max ln L is the polished one).
  int polish_calls = 0;
  // When this is > 0 (it overrides slices): slices = round(this * free parameters) (sampler
  // Settings::slices_per_dimension).
  double slices_per_dimension = 0.0;
  // > 0: the posterior is refined by an ensemble of this many steps after the nested run
  // (sampler Settings::ensemble; sampler/ensemble.hpp says why); ln Z is unchanged.
  int ensemble_steps = 0;
  // How the polish maximises: "nelder_mead" (with restarts) or "bobyqa" (optimize/bobyqa.hpp).
  std::string polish_method = "nelder_mead";
  // "nested" (the paper's: sample, then polish the best point) or "optimise": no sampler; the
  // polish runs from each of `starts` (name -> value maps; every free parameter must be given)
  // with polish_calls calls each and the best wins. The result then has a maximum ln L but no
  // evidence or posterior. `start_steps` (name -> unit-cube step) sets the first steps of the
  // parameters it names (others: 0.01).
  std::string search = "nested";
  io::Json starts = io::Json::array();
  io::Json start_steps = io::Json::object();
  // name -> {median, sd} (a result's "posterior"): the other parameters' first steps are twice
  // their sd in the unit cube (at most 0.1), as polish_from's.
  io::Json start_posterior = io::Json::object();
  // Screening before an optimised search: screen_draws points that are starts[0] with the
  // parameters named in screen_parameters drawn from their priors (seeded), evaluated once;
  // the polish then runs from the best starts.size() of the starts and the draws together.
  // A local polish from the cell's centre can miss the basin a subhalo elsewhere in the cell
  // reaches (full-size p1/smooth eBPL, cell 4: 10.8 nats short of the sampled cell).
  int screen_draws = 0;
  io::Json screen_parameters = io::Json::array();  // names or globs
  // Starts polished after screening: the best this many of the starts and the draws (0: as
  // many as `starts`).
  int polish_starts = 0;
  // Non-empty (source keys, e.g. {"interpolation": "delaunay"}): an optimised search first
  // screens and polishes on a surrogate likelihood, the model with these keys set on its
  // pixelised source, then polishes the surrogate's best point on the model's own likelihood
  // with surrogate_polish_calls calls. The nearest-cell likelihood jumps as the mesh is
  // re-traced, so a local search on it stalls where a heavy subhalo needs the macro model to
  // travel tens of posterior sd (p1/m5e9 eBPL + pixelised: optimised cells 29.7 nats against
  // the refine's 255.5); the Delaunay interpolation of the same mesh is continuous in the mass.
  io::Json surrogate_source = io::Json::object();
  int surrogate_polish_calls = 0;
  // Per-cluster volumes for separated modes (sampler Settings::clustering).
  bool clustering = false;
};

struct SearchSpec {
  std::string name;
  io::Json model;  // "sublens/model" with priors
  std::string priors_from;
  std::vector<std::string> fix;
  std::vector<std::string> fresh;
  // Globs of parameters whose priors are passed, after priors_from, from the result file
  // given to fit-smooth --external-priors (RunOptions::external_priors), when one is given;
  // without it the search keeps the chain's priors. The decomposed pixelised mass search
  // starts from the parametric-source decomposed fit this way: from Table 2's broad priors
  // its nested search ended on the rough nearest-cell likelihood in a needle-shaped NFW
  // (|e| > 1, q clipped to 0.0005, Psi at its lower bound), thousands of nats below the fit
  // the parametric chain finds.
  std::vector<std::string> external_priors;
  // Pixelised chain (paper §3.2, notes/pyautolens.md §7): "source_from" replaces the model's
  // source entry by an earlier search's maximum-likelihood source (fixed), so that a mass
  // refit takes its mass priors from one search and its source from another;
  // "adapt_image_from" names the earlier search whose best-fit model image is the adapt
  // image of a brightness mesh / adaptive regularisation (pipeline/search.hpp AdaptImage).
  std::string source_from;
  std::string adapt_image_from;
  // Keys set on the model's source after source_from (e.g. {"interpolation": "delaunay"}: an
  // optimised mass refit on the continuous Delaunay likelihood, which a local optimiser can
  // climb, where the nearest-cell mesh's jumps stop it within a few hundred calls).
  io::Json source_overrides = io::Json::object();
  SearchSampling sampling;
  // An optimised search's first step in the unit cube for every parameter (sampler
  // "start_step"; 0: twice the previous search's posterior sd).
  double start_step = 0.0;
  io::Json likelihood;  // per-search overrides of the pipeline's likelihood settings
};

struct Pipeline {
  std::string description;
  io::Json likelihood;  // mask_radius, sub_grid, source settings...
  PriorPassingSettings prior_passing;
  io::Json prior_passing_json = io::Json::object();  // as written, carried into smooth.json
  std::vector<SearchSpec> searches;
  std::string file;

  static Pipeline read(const std::string& path);
  static Pipeline from_json(const io::JsonDocument& document);
  const SearchSpec* find(const std::string& name) const;
};

// Replaces a {"type": "stellar", "name": N, "mass_to_light": prior} entry of the model's mass
// list by the light model's profiles as mass (kappa = Psi * I, paper §3.1.1), all fixed but
// one shared mass-to-light ratio: the first component carries the prior, the others
// {"same_as": "N.mass_to_light"}. `light` is a fit-light output (a model whose "mass" or
// "source" list holds the cored Sersics).
io::Json expand_stellar(const io::Json& model, const io::JsonNode& light);
bool has_stellar_placeholder(const io::Json& model);

}  // namespace sublens::pipeline
