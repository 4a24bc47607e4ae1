// The subhalo grid search of paper §3.2.4: an n x n grid of cells over [-h, h]^2 (the paper:
// 5 x 5 over +-1", 0.4" cells, not the PyAutoLens default of +-3"); in each cell the macro
// model plus an NFW subhalo (Ludlow 2016 c(M)) at the lens redshift, its centre uniform in the
// cell and log10 m200 uniform in [6, 11]; Delta L = max ln L(cell) - max ln L(no subhalo).
// Cells are numbered k = row * n + column, column 0 at the left (x = -h), row 0 at the bottom.
#pragma once

#include <string>
#include <vector>

#include "io/json.hpp"

namespace sublens::pipeline {

struct GridSpec {
  int cells_per_side = 5;
  double half_extent = 1.0;  // arcsec
  double log10_m200_min = 6.0;
  double log10_m200_max = 11.0;

  int cell_count() const { return cells_per_side * cells_per_side; }
  double cell_size() const { return 2.0 * half_extent / cells_per_side; }
  // DataError when the grid is empty or a cell falls outside the image of half-size `limit`.
  void validate(double image_half_size, const core::Location& where) const;
  static GridSpec from_json(const io::JsonNode& node);
  io::Json to_json() const;
};

struct CellBounds {
  int index, column, row;
  double x_min, x_max, y_min, y_max;
};

CellBounds cell_bounds(const GridSpec& grid, int index);

// The paper's verdict on a maximum Delta L: <= 5 none, <= 10 plausible, > 10 detection.
std::string detection_verdict(double delta_log_likelihood);

// The subhalo entry of the model: an nfw_m200 named `name` ("subhalo"; the second-subhalo
// search's "subhalo_2") whose centre is uniform in the cell and whose mass is log-uniform in
// [10^min, 10^max] Msun.
io::Json subhalo_profile_for_cell(const GridSpec& grid, const CellBounds& cell,
                                  const std::string& name = "subhalo");
// The refine stage's subhalo (paper §3.2.4): centre Gaussian(sigma) at a position, limited to
// +-limit, the same mass prior.
io::Json subhalo_profile_refine(const GridSpec& grid, double x, double y, double sigma,
                                double limit, const std::string& name = "subhalo");

// The name of the next subhalo to search for in a model: "subhalo" when its mass list has no
// entry named "subhalo" or "subhalo_<n>", else "subhalo_<count + 1>".
std::string next_subhalo_name(const io::Json& model);

// Appends a profile to a model's "mass" list.
io::Json with_extra_mass(const io::Json& model, const io::Json& profile);

}  // namespace sublens::pipeline
