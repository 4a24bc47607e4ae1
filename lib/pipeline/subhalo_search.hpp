// grid-search and refine (paper §3.2.4; issue 8): the baseline refit of the smooth model,
// one search per grid cell with an NFW subhalo confined to the cell, the Delta L and
// Delta ln Z maps, and the refinement of the best cell with a Gaussian position prior.
// Every cell is its own search (and file), so Make or a cluster runs cells in parallel and a
// killed cell resumes from its checkpoint.
#pragma once

#include <optional>
#include <string>

#include "io/json.hpp"
#include "pipeline/search.hpp"
#include "pipeline/subhalo_grid.hpp"

namespace sublens::pipeline {

struct SubhaloSearchSettings {
  GridSpec grid;
  int cell_live_points = 50;        // PyAutoLens SLaM: 50 per cell
  int baseline_live_points = 100;   // the no-subhalo refit
  int refine_live_points = 100;
  double dlogz = 0.5;
  int slices = 5;                // slice moves per new point (0: the sampler's max(5, 2d))
  std::string method = "auto";   // sampler proposal method
  double refine_position_sigma = 0.5;  // arcsec (paper)
  io::Json likelihood;                 // overrides of the smooth result's likelihood settings
};

// The macro model with every prior passed from the smooth result (Gaussian at the median,
// sigma = max(3 sigma, floor), original limits), as the paper's subhalo pipeline.
io::Json macro_model(const io::JsonNode& smooth, const PriorPassingSettings& passing);
// The likelihood settings of the smooth result.
model::LikelihoodSettings smooth_likelihood(const io::JsonNode& smooth, const io::Json& overrides);

io::Json run_baseline(const io::JsonNode& smooth, const SubhaloSearchSettings& settings, const DatasetRef& dataset,
                      const RunOptions& options, const std::string& directory, const io::Provenance& provenance);
io::Json run_cell(const io::JsonNode& smooth, int cell, const SubhaloSearchSettings& settings,
                  const DatasetRef& dataset, const RunOptions& options, const std::string& directory,
                  const io::Provenance& provenance);
// Assembles DIR/grid.json and DIR/grid.fits from DIR/baseline.json and DIR/cells/<k>.json.
io::Json collect_grid(const io::JsonNode& smooth, const SubhaloSearchSettings& settings, const DatasetRef& dataset,
                      const std::string& directory, const io::Provenance& provenance);

// The refine stage: the macro model + a subhalo with a Gaussian position prior at the best
// cell's maximum-likelihood position; with `truth`, whether the truth lies inside the 68% and
// 99% intervals and the mass bias factor 10^(median log10 m200 - true).
io::Json run_refine(const io::JsonNode& grid, const SubhaloSearchSettings& settings, const DatasetRef& dataset,
                    const io::JsonNode* truth, const RunOptions& options, const std::string& directory,
                    const io::Provenance& provenance);

// log10 of the m200 posterior summary: quantiles map through the monotonic log.
io::Json log10_mass_summary(const io::Json& m200_entry);

}  // namespace sublens::pipeline
