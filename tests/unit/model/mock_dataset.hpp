// A small Table 1-like mock shared by the likelihood tests: power law + shear lens, cored
// Sersic source (Table 1 values), simulated on a size x size field.
#pragma once

#include <cstdint>

#include "imaging/simulation.hpp"
#include "lensing/image_positions.hpp"
#include "lensing/lens_model.hpp"
#include "lensing/tracer.hpp"
#include "model/positions.hpp"

namespace sublens::model::testing {

inline imaging::Simulation small_mock(std::uint64_t seed, int size) {
  const auto document = io::parse_json(R"({"schema": "sublens/model", "version": 1,
    "redshifts": {"lens": 0.2, "source": 2.5},
    "mass": [{"type": "power_law", "centre": [0.01, -0.02], "q": 0.8, "phi": 40, "einstein_radius": 0.85, "slope": 2.1},
             {"type": "shear", "gamma1": 0.02, "gamma2": -0.01}],
    "source": {"type": "cored_sersic", "centre": [0.08, -0.03], "q": 0.55, "phi": 30, "intensity": 2.0,
               "effective_radius": 0.11, "sersic_index": 2.0, "radius_break": 0.01}})", "mock.json");
  const auto lens = lensing::LensModel::from_json(io::JsonNode(document));
  imaging::SimulationSettings settings;
  settings.size = size;
  return imaging::simulate(lens, settings, seed);
}

// The images of the mock's source centre (0.08, -0.03) under its true lens
// (lensing::image_positions) as a positions threshold of `threshold` arcsec.
inline PositionsThreshold source_centre_images(const imaging::Simulation& mock, double threshold) {
  const lensing::LensModel& truth = mock.model;
  PositionsThreshold positions;
  for (const auto& image : lensing::image_positions(
           [&truth](const double* x, const double* y, std::size_t n, double* ax, double* ay) {
             lensing::deflections(truth, x, y, n, ax, ay);
           },
           0.08, -0.03)) {
    positions.x.push_back(image.x);
    positions.y.push_back(image.y);
  }
  positions.threshold = threshold;
  return positions;
}

}  // namespace sublens::model::testing
