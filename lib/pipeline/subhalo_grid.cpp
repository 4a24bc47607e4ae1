#include "pipeline/subhalo_grid.hpp"

#include <cmath>

#include "core/error.hpp"

namespace sublens::pipeline {

using core::DataError;

void GridSpec::validate(double image_half_size, const core::Location& where) const {
  if (cells_per_side < 1) {
    throw DataError(where, "the grid has no cells", std::to_string(cells_per_side) + " per side",
                    "at least 1");
  }
  if (!(half_extent > 0)) {
    throw DataError(where, "grid half-extent must be positive", core::to_string_exact(half_extent));
  }
  if (half_extent > image_half_size) {
    throw DataError(where, "grid cells fall outside the image",
                    "half-extent " + core::to_string_exact(half_extent) + "\"",
                    "at most the image half-size " + core::to_string_exact(image_half_size) + "\"");
  }
  if (!(log10_m200_min < log10_m200_max)) {
    throw DataError(where, "subhalo mass prior is empty",
                    "[" + core::to_string_exact(log10_m200_min) + ", " + core::to_string_exact(log10_m200_max) + "]",
                    "lower < upper");
  }
}

GridSpec GridSpec::from_json(const io::JsonNode& node) {
  node.reject_unknown_keys({"cells_per_side", "half_extent", "log10_m200_min", "log10_m200_max"});
  GridSpec grid;
  if (node.has("cells_per_side")) grid.cells_per_side = static_cast<int>(node.at("cells_per_side").integer());
  grid.half_extent = node.number_or("half_extent", grid.half_extent);
  grid.log10_m200_min = node.number_or("log10_m200_min", grid.log10_m200_min);
  grid.log10_m200_max = node.number_or("log10_m200_max", grid.log10_m200_max);
  return grid;
}

io::Json GridSpec::to_json() const {
  return {{"cells_per_side", cells_per_side},
          {"half_extent", half_extent},
          {"log10_m200_min", log10_m200_min},
          {"log10_m200_max", log10_m200_max}};
}

CellBounds cell_bounds(const GridSpec& grid, int index) {
  if (index < 0 || index >= grid.cell_count()) {
    throw core::InputError(core::Location{"", "--cell"}, "cell index out of range", std::to_string(index),
                           "0 to " + std::to_string(grid.cell_count() - 1));
  }
  CellBounds cell;
  cell.index = index;
  cell.column = index % grid.cells_per_side;
  cell.row = index / grid.cells_per_side;
  const double size = grid.cell_size();
  cell.x_min = -grid.half_extent + cell.column * size;
  cell.x_max = cell.x_min + size;
  cell.y_min = -grid.half_extent + cell.row * size;
  cell.y_max = cell.y_min + size;
  return cell;
}

std::string detection_verdict(double delta_log_likelihood) {
  if (!(delta_log_likelihood > 5.0)) return "none";
  if (delta_log_likelihood <= 10.0) return "plausible";
  return "detection";
}

io::Json subhalo_profile_for_cell(const GridSpec& grid, const CellBounds& cell, const std::string& name) {
  io::Json profile = io::Json::object();
  profile["type"] = "nfw_m200";
  profile["name"] = name;
  profile["centre"] = {io::Json{{"uniform", {cell.x_min, cell.x_max}}},
                       io::Json{{"uniform", {cell.y_min, cell.y_max}}}};
  profile["m200"] = {{"log_uniform", {std::pow(10.0, grid.log10_m200_min), std::pow(10.0, grid.log10_m200_max)}}};
  return profile;
}

io::Json subhalo_profile_refine(const GridSpec& grid, double x, double y, double sigma, double limit,
                                const std::string& name) {
  io::Json profile = io::Json::object();
  profile["type"] = "nfw_m200";
  profile["name"] = name;
  profile["centre"] = {io::Json{{"gaussian", {x, sigma}}, {"limits", {-limit, limit}}},
                       io::Json{{"gaussian", {y, sigma}}, {"limits", {-limit, limit}}}};
  profile["m200"] = {{"log_uniform", {std::pow(10.0, grid.log10_m200_min), std::pow(10.0, grid.log10_m200_max)}}};
  return profile;
}

std::string next_subhalo_name(const io::Json& model) {
  int count = 0;
  if (model.contains("mass") && model["mass"].is_array()) {
    for (const auto& profile : model["mass"]) {
      const std::string name = profile.value("name", std::string());
      if (name == "subhalo" || name.rfind("subhalo_", 0) == 0) ++count;
    }
  }
  return count == 0 ? std::string("subhalo") : "subhalo_" + std::to_string(count + 1);
}

io::Json with_extra_mass(const io::Json& model, const io::Json& profile) {
  io::Json out = model;
  if (!out.contains("mass") || !out["mass"].is_array()) out["mass"] = io::Json::array();
  out["mass"].push_back(profile);
  return out;
}

}  // namespace sublens::pipeline
