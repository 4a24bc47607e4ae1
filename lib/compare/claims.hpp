// The claims table (issue 9 item 3): for each of the paper's results (paper-values.json
// "results") our maximum Delta L, its cell, the verdict and the refined subhalo mass beside
// the paper's; for each claim C1-C8 whether it is reproduced, with the numbers that decide it.
//
// Our results are read from RESULTS/<projection>/<dataset>/<model>-<source>/{grid,refine}.json
// with projection p1|p2, dataset smooth|m5e8|m5e9 (grid.json: "sublens/grid" v1 with "max"
// {delta_log_likelihood, column, row, verdict} and "cells"; refine.json: "sublens/refine" v1
// with "posterior"["subhalo.log10_m200"] and optional "truth").
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "io/json.hpp"

namespace sublens::compare {

struct OurResult {
  bool present = false;
  double max_delta_logl = 0;
  int column = -1, row = -1;
  std::string verdict;
  std::vector<double> cell_delta_logl;  // by cell index
  int cells_per_side = 0;
  bool refined = false;
  bool refine_stale = false;  // refine.json was made from another version of grid.json
  // The refine ended more than 10 below the grid's best cell (its search never reached the
  // cell's maximum, the refine tool's warning): its mass is not the cell's subhalo's, so it is
  // not used, as a stale one.
  bool refine_unconverged = false;
  double refine_delta_logl = 0;
  double log10_m200_median = 0, log10_m200_lo68 = 0, log10_m200_hi68 = 0;
  double log10_m200_lo99 = 0, log10_m200_hi99 = 0;
  std::optional<bool> truth_in_99;
  std::optional<double> mass_bias_factor;
  // The refined subhalo's distance from the injected one [arcsec], and the grid's cell size:
  // a refined subhalo farther than one cell from the truth is another subhalo, not the
  // injected one recovered (found_injected).
  std::optional<double> truth_distance;
  double cell_size = 0;
  // The injected subhalo's position [arcsec]: the nfw_m200 of the dataset's truth.json
  // (beside the fit's folder), else the paper's position for the projection.
  double truth_x = 0, truth_y = 0;
  // A pixelised grid's max Delta L on other KMeans meshes (mesh_noise.json, when made): over
  // `meshes` meshes its mean and sd and the fraction above 5.
  int meshes = 0;
  double mesh_mean = 0, mesh_sd = 0, mesh_fraction_above_5 = 0;
  bool found_injected() const { return truth_distance && *truth_distance <= cell_size; }
};

struct ClaimVerdict {
  std::string id;         // "C1"
  std::string text;       // the claim as the paper states it
  std::string status;     // "reproduced", "not reproduced", "not run"
  std::string evidence;   // the numbers that decide it
};

struct ClaimsReport {
  std::vector<io::Json> rows;  // one per paper result: paper's and ours
  std::vector<ClaimVerdict> claims;
  std::string markdown() const;
  std::string latex() const;
  io::Json to_json() const;
};

std::string dataset_name(const io::Json& subhalo_m200);  // null -> smooth, 5e8 -> m5e8
OurResult read_our_result(const std::string& results_dir, int projection, const std::string& dataset,
                          const std::string& model, const std::string& source);
ClaimsReport evaluate_claims(const std::string& results_dir, const io::JsonNode& paper_values);

}  // namespace sublens::compare
