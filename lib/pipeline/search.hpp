// One non-linear search of a pipeline (paper §3.2): a model with priors fitted to a dataset
// by nested sampling, written as a result JSON ("sublens/result" v1), a samples FITS and the
// best fit's model / residual / normalised residual images. Finished searches are reused
// when the pipeline is run again (resumable after a kill; the sampler's checkpoint resumes a
// search that was interrupted half-way).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "imaging/dataset.hpp"
#include "io/json.hpp"
#include "io/fits.hpp"
#include "io/provenance.hpp"
#include "model/imaging_likelihood.hpp"
#include "model/pixelised_likelihood.hpp"
#include "pipeline/pipeline.hpp"

namespace sublens::pipeline {

inline constexpr const char* kResultSchema = "sublens/result";
inline constexpr int kResultVersion = 1;

struct RunOptions {
  std::uint64_t seed = 1;
  int threads = 1;
  bool quiet = false;
  double live_points_scale = 1.0;  // the quick reproduction scales every search's live points
  int min_live_points = 10;
  double checkpoint_seconds = 60.0;
  bool reuse_finished = true;  // a result file already present for the same inputs is kept
  std::vector<std::string> reuse_from;  // other output folders whose identical finished searches are copied
  // A finished search is reused only with its samples file (a refine's samples draw Fig. 7;
  // a fit's chain needs only its results and fit images, which a reuse remakes when missing).
  bool reuse_requires_samples = false;
  // Non-empty: run the chain up to and including this search, write no smooth.json and
  // return that search's result (the DAG runs a dataset's shared first search once and the
  // four chains reuse it).
  std::string stop_after;
  // A result JSON (another chain's smooth.json or search result) whose posterior sets the
  // priors of each search's SearchSpec::external_priors parameters; empty: not used.
  std::string external_priors;
};

struct DatasetRef {
  const imaging::Dataset* dataset = nullptr;
  std::string label;   // path as given
  std::string sha256;  // imaging::content_sha256 of the dataset (not of its file: headers carry provenance)
  // What the tools pass: the dataset read from `label`, named by its content.
  static DatasetRef of(const imaging::Dataset& dataset, std::string label) {
    return {&dataset, std::move(label), imaging::content_sha256(dataset)};
  }
};

// The adapt image of a pixelised search (paper §3.2; notes/pyautolens.md §6.1 and §7 search
// [3]): the MODEL image of an earlier search's best fit (DIR/<search>.fit.fits, which that
// search wrote), with values below floor_fraction x max raised to that floor
// (inversion::adapt_image_with_floor, PyAutoLens hyper_minimum_percent). A result that used
// one records it as "adapt_image": {"search", "file", "sha256", "hdu": "MODEL",
// "floor_fraction"}; the file's checksum makes a later reader (the subhalo grid) rebuild
// exactly the same brightness mesh or refuse.
struct AdaptImage {
  std::string search;  // the search whose best fit it is
  std::string file;    // its fit FITS, as written
  std::string sha256;  // of that file
  io::Image model;     // the full-field MODEL image (zero outside that search's mask)
  double floor_fraction = 0.01;
  io::Json to_json() const;
};

// Reads DIR/<search>.fit.fits (InputError naming the file when missing or unreadable).
AdaptImage read_adapt_image(const std::string& search, const std::string& directory);

// The adapt image a result (a search result or smooth.json) was fitted with: none when the
// result has no "adapt_image" entry. The file is looked for where it was written, then next
// to the result file; DataError naming result.file() and "adapt_image.sha256" when its
// checksum differs (the earlier fit was redone since).
std::optional<AdaptImage> adapt_image_of_result(const io::JsonNode& result);

// Gives the likelihood the adapt image: its masked pixels, floored (this recomputes the
// brightness mesh centres). Call before sampling.
void configure_likelihood(model::PixelisedLikelihood& likelihood, const AdaptImage& adapt);

// The subhalo searches rebuild the smooth fit's likelihood for each cell: configure a
// pixelised likelihood from a result's "adapt_image" (does nothing when there is none;
// InputError when the likelihood needs an adapt image and the result has none).
void configure_likelihood_from_result(model::PixelisedLikelihood& likelihood, const io::JsonNode& result);

// The type of a model's "source" entry ("" when it has none), and the model with `keys` set on
// that entry: the grid's source overrides and a surrogate likelihood both change a pixelised
// source's keys (its mesh interpolation), and each caller refuses other sources its own way.
std::string source_type_of(const io::Json& model);
io::Json with_source_keys(io::Json model, const io::Json& keys);

// Runs (or reuses) one search; returns its result document. `model` is the fully resolved
// model (priors passed, stellar entries expanded). Files: DIR/<name>.json,
// DIR/<name>.samples.fits, DIR/<name>.fit.fits. `adapt` (may be null) is the adapt image of
// a pixelised source that needs one (a brightness mesh or adaptive regularisation: InputError
// naming the search when it is missing); the result records it.
io::Json run_search(const std::string& name, const io::Json& model, const SearchSampling& sampling,
                    const model::LikelihoodSettings& likelihood, const DatasetRef& dataset,
                    const RunOptions& options, const std::string& directory,
                    const io::Provenance& provenance, const AdaptImage* adapt = nullptr);

// ln L of a model at each of `points`, given by name (as polish_from's `start`; other names
// ignored), through one evaluator; -infinity where the likelihood rejects a point
// (NumericalError, e.g. a failed inversion).
std::vector<double> log_likelihoods_at(const std::string& label, const io::Json& model_json,
                                       const std::vector<io::Json>& points,
                                       const model::LikelihoodSettings& likelihood, const DatasetRef& dataset,
                                       const AdaptImage* adapt = nullptr);

// Polishes the maximum ln L of a model from a point given by name: `start` maps names to
// values (every free parameter of the model must be there; other names, e.g. a grid cell's
// subhalo, are ignored; max_likelihood_by_name gives a result's). Nelder-Mead with restarts
// in the prior's unit cube, steps of twice the posterior sd of `posterior` (name -> {median,
// sd}, a result's "posterior") where it names the parameter, else 0.01. The subhalo grid uses
// it to polish its no-subhalo baseline from the best cells' macro models. Returns
// {"start_log_likelihood", "max_log_likelihood", "max_likelihood" (name -> value), "calls",
// "converged", "restarts"}.
// `method` as SearchSampling::polish_method; `unit_steps` (name -> step in the unit cube)
// overrides the steps of the parameters it names.
io::Json polish_from(const std::string& label, const io::Json& model_json, const io::Json& start,
                     const io::Json& posterior, std::int64_t calls,
                     const model::LikelihoodSettings& likelihood, const DatasetRef& dataset,
                     const AdaptImage* adapt = nullptr, const std::string& method = "nelder_mead",
                     const io::Json& unit_steps = io::Json());

// The positions threshold a fit sets for later searches (model/positions.hpp; PyAutoLens
// result.image_plane_multiple_image_positions and positions_threshold_from(factor,
// minimum_threshold), notes/pyautolens.md §7): the images, under the model at `point` (by
// name, as polish_from's start), of its source's brightest point (a parametric source's
// first profile centre; a pixelised source's brightest reconstructed pixel), found by
// lensing::image_positions inside the fit's mask radius; the threshold is
// max(factor x their largest traced separation, minimum_threshold). DataError naming `label`
// when fewer than two images are found (the point is singly imaged: no constraint).
struct PositionsSettings {
  double factor = 3.0;
  double minimum_threshold = 0.2;  // arcsec
  double solver_spacing = 0.02;    // arcsec: the triangle grid of lensing::image_positions
};
struct PositionsOfFit {
  model::PositionsThreshold positions;
  io::Json record;  // the source point, the images (x, y, magnification), the threshold and how it was set
};
PositionsOfFit positions_threshold_of(const std::string& label, const io::Json& model_json, const io::Json& point,
                                      const model::LikelihoodSettings& likelihood, const DatasetRef& dataset,
                                      const AdaptImage* adapt = nullptr, const PositionsSettings& settings = {});

// A result's maximum-likelihood point as name -> value (earlier versions wrote a polished
// result's as an array in the order of "parameters").
io::Json max_likelihood_by_name(const io::Json& result);

// Runs every search of a pipeline in order, passing priors ("priors_from"), fixed sources
// ("source_from") and adapt images ("adapt_image_from"); the final result is also written
// as DIR/smooth.json. When the last search fits only source parameters with the mass fixed
// (the pixelised chain's final refit of the mesh and regularisation, paper §3.2), smooth.json
// is the result of the search it took its priors from (the mass search: model, posterior
// and evidence of the lens mass), with the source entry replaced by the last search's
// maximum-likelihood source and its adapt image; "source_refit" summarises that last search. `stellar` is the fit-light model for "stellar" placeholders (may be null).
io::Json run_pipeline(const Pipeline& pipeline, const DatasetRef& dataset, const io::JsonNode* stellar,
                      const RunOptions& options, const std::string& directory,
                      const io::Provenance& provenance);

// The fit's mask (model::fit_mask) of `settings` on the dataset, or a DataError naming `radius`
// (where the mask radius was set) when the circle leaves no pixel, or the dataset's MASK when
// it shares none with the circle.
void require_fit_mask(const DatasetRef& dataset, const model::LikelihoodSettings& settings,
                      const core::Location& radius);

// What run_pipeline would refuse, found before anything is written (fit-smooth calls it before
// making its output folder), for the searches up to options.stop_after: a search to stop after
// that the pipeline lacks; a search's likelihood settings, or a mask that leaves no pixel of the
// dataset (named as the pipeline's mask_radius or the dataset's MASK); a "stellar" placeholder
// without `stellar`; an unknown profile or a bad prior of the model's mass and parametric source
// (a pixelised source's regularisation priors are read when its search starts);
// --external-priors that is not a search result (schema).
void check_pipeline_inputs(const Pipeline& pipeline, const DatasetRef& dataset, const io::JsonNode* stellar,
                           const RunOptions& options);

// The likelihood settings of a search: the pipeline's, overridden by the search's.
model::LikelihoodSettings likelihood_settings(const Pipeline& pipeline, const SearchSpec& search);

// Checks that a result came from this dataset (its checksum), naming both on mismatch.
void require_same_dataset(const io::JsonNode& result, const DatasetRef& dataset);

}  // namespace sublens::pipeline
