// Voronoi (nearest-cell) vs Delaunay (barycentric) mapping (issue 7; paper §4 blames its
// "patchy" posteriors on the nearest-cell mapping): ln Z of a pixelised source along a 1-D
// scan of the Einstein radius, every other parameter at the truth, for both mappings, on a
// simulated Table 1-like dataset (power law + shear lens, cored Sersic source, 0.05" pixels,
// mask radius 3", 4x4 inversion sub-grid, 30x30 magnification mesh, constant
// regularisation with a fixed coefficient). Two scans: a fine one (step 2e-4") where a
// continuous ln Z would be smooth (curvature alone gives ~1 nat of second difference) and
// a wide one (step 2e-3"). Each ln Z is also split into its terms (chi^2, s^T H s, the two
// log determinants) with their roughness, to show where the jumps come from. Prints JSON (one document) to stdout or to the path given as argv[1]:
// per scan the parameter values, ln Z per mapping and its roughness (inversion/scan.hpp: the
// RMS second difference, and its median, which the few Delaunay edge flips do not move).
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "imaging/simulation.hpp"
#include "inversion/scan.hpp"
#include "io/atomic_output.hpp"
#include "io/json.hpp"
#include "io/provenance.hpp"
#include "lensing/lens_model.hpp"
#include "model/parameterisation.hpp"
#include "model/pixelised_likelihood.hpp"

namespace {

using namespace sublens;

constexpr double kTrueEinsteinRadius = 0.85;
constexpr double kCoefficient = 1.0;  // fixed constant regularisation (near the evidence optimum at the truth)

const char* kTruth = R"({"schema": "sublens/model", "version": 1,
  "redshifts": {"lens": 0.2, "source": 2.5},
  "mass": [{"type": "power_law", "centre": [0.01, -0.02], "q": 0.8, "phi": 40, "einstein_radius": 0.85, "slope": 2.1},
           {"type": "shear", "gamma1": 0.02, "gamma2": -0.01}],
  "source": {"type": "cored_sersic", "centre": [0.08, -0.03], "q": 0.55, "phi": 30, "intensity": 2.0,
             "effective_radius": 0.11, "sersic_index": 2.0, "radius_break": 0.01}})";

std::string fit_model(const std::string& interpolation) {
  return R"({"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.2, "source": 2.5},
    "mass": [{"type": "power_law", "centre": [0.01, -0.02], "q": 0.8, "phi": 40,
              "einstein_radius": {"uniform": [0.5, 1.5]}, "slope": 2.1},
             {"type": "shear", "gamma1": 0.02, "gamma2": -0.01}],
    "source": {"type": "pixelised", "mesh": "magnification", "mesh_shape": [30, 30], "interpolation": ")" +
         interpolation + R"(", "regularisation": {"type": "constant", "coefficient": )" +
         std::to_string(kCoefficient) + "}}}";
}

}  // namespace

int main(int argc, char** argv) {
  const auto truth_document = io::parse_json(kTruth, "pixelised_scan:truth");
  const auto lens = lensing::LensModel::from_json(io::JsonNode(truth_document));
  imaging::SimulationSettings simulation;
  simulation.size = 120;  // 6" field: the 3" mask fits
  const imaging::Simulation mock = imaging::simulate(lens, simulation, 2022);
  model::LikelihoodSettings settings;
  settings.mask_radius = 3.0;

  io::Json out = io::Json::object();
  out["dataset"] = {{"size", mock.dataset.nx()}, {"pixel_scale", mock.dataset.pixel_scale}, {"seed", 2022},
                    {"true_einstein_radius", kTrueEinsteinRadius}};
  out["settings"] = {{"mask_radius", 3.0}, {"sub_grid", 4}, {"mesh", "magnification 30x30"},
                     {"regularisation", "constant"}, {"coefficient", kCoefficient}};
  struct Scan {
    const char* name;
    double half_width;
    int points;
  };
  const Scan scans[] = {{"fine", 0.01, 101}, {"wide", 0.1, 101}};
  for (const Scan& scan : scans) {
    io::Json entry = io::Json::object();
    std::vector<double> values;
    for (int k = 0; k < scan.points; ++k) {
      values.push_back(kTrueEinsteinRadius - scan.half_width + 2.0 * scan.half_width * k / (scan.points - 1));
    }
    entry["einstein_radius"] = values;
    entry["step"] = 2.0 * scan.half_width / (scan.points - 1);
    for (const char* interpolation : {"nearest_cell", "delaunay"}) {
      const auto document = io::parse_json(fit_model(interpolation), "pixelised_scan:model");
      const auto model = model::ModelParameterisation::from_json(io::JsonNode(document));
      const model::PixelisedLikelihood likelihood(mock.dataset, model, settings);
      // ln Z and its terms (-2 ln Z = chi^2 + s^T H s + ln det(F+H) - ln det H + const): where
      // the jumps come from - the mapping (chi^2) or the mesh's neighbour graph (H).
      std::vector<double> log_z, chi2, reg, log_det_system, log_det_reg;
      for (double value : values) {
        const model::PixelisedFit fit = likelihood.fit(model, &value);
        log_z.push_back(fit.inversion.log_evidence);
        chi2.push_back(fit.inversion.chi2);
        reg.push_back(fit.inversion.regularisation_term);
        log_det_system.push_back(fit.inversion.log_det_curvature_reg);
        log_det_reg.push_back(fit.inversion.log_det_reg);
      }
      const double roughness = inversion::scan_roughness(log_z);
      const double median_roughness = inversion::scan_median_roughness(log_z);
      entry[interpolation] = {
          {"log_evidence", log_z},
          {"roughness", roughness},
          {"median_roughness", median_roughness},
          {"terms", {{"chi_squared", chi2}, {"regularisation", reg}, {"log_det_curvature_reg", log_det_system},
                     {"log_det_reg", log_det_reg}}},
          {"terms_roughness",
           {{"chi_squared", inversion::scan_roughness(chi2)}, {"regularisation", inversion::scan_roughness(reg)},
            {"log_det_curvature_reg", inversion::scan_roughness(log_det_system)},
            {"log_det_reg", inversion::scan_roughness(log_det_reg)}}}};
      std::fprintf(stderr, "%s %s: roughness %.4f nats, median %.4f (%s)\n", scan.name, interpolation, roughness,
                   median_roughness,
                   entry[interpolation]["terms_roughness"].dump().c_str());
    }
    out["scans"][scan.name] = entry;
  }
  io::Provenance provenance = io::Provenance::for_tool("bench-pixelised_scan", argc, argv);
  provenance.seed = 2022;
  out["provenance"] = provenance.to_json();
  io::write_json(argc > 1 ? argv[1] : "-", out);  // atomic when a path is given
  return 0;
}
