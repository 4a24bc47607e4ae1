// The measured properties of a lens galaxy that the paper's galaxy is tuned to (issue 4
// item 2; He et al. 2022 §2): Einstein radius, stellar dominance inside ~0.7", central
// kappa_stars / kappa_DM, core size, inner axis ratio and isophote twist; and host m200/r200.
//
// Every measurement works on a KappaField: either the exact projection of the 3-D model or a
// map (bilinear interpolation between pixel centres), so particles and truth are measured the
// same way.
//  - Azimuthal mean kappa(r): mean over TargetSettings::angles equally spaced points.
//  - Mean kappa inside R: 2/R^2 int_0^R kappa(r) r dr (trapezoid, step radial_step);
//    theta_E is the first R where it falls to 1 (circularised, as reference/galaxy-model.json).
//  - Central kappa: mean inside central_radius (a map's centre pixel alone is noisy).
//  - Core radius: where d ln kappa / d ln r of the azimuthal mean reaches -1/2, the core
//    radius r_c of a cored isothermal kappa ~ (r^2 + r_c^2)^(-1/2).
//  - Isophotes: the iso-kappa contour found along `angles` rays (first crossing outward,
//    bisection), a centred ellipse fitted by linear least squares A x^2 + B xy + C y^2 = 1;
//    its level is iterated so the circularised radius sqrt(ab) equals the requested r.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "io/fits.hpp"
#include "io/json.hpp"
#include "particles/galaxy_model.hpp"
#include "particles/kappa_map.hpp"
#include "particles/particle_table.hpp"

namespace sublens::particles {

// kappa of stars and of dark matter at sky offsets in arcsec (NaN outside a map).
struct KappaField {
  std::function<double(double, double)> stars;
  std::function<double(double, double)> dark;
  double total(double x, double y) const { return stars(x, y) + dark(x, y); }
};

KappaField field_of_model(const GalaxyModel& model, const LineOfSight& line_of_sight,
                          const LensUnits& units);
// The maps must outlive the field.
KappaField field_of_maps(const KappaMaps& maps, const MapGrid& grid);

struct TargetSettings {
  int angles = 360;
  double radial_step_arcsec = 0.002;
  double central_radius_arcsec = 0.05;
  double stellar_fraction_radius_arcsec = 0.7;  // "stars dominate inside ~0.7 arcsec"
  double max_radius_arcsec = 4.0;               // search range of theta_E and crossings
  std::vector<double> isophote_radii_arcsec{0.2, 0.3, 0.5, 0.7, 1.0, 1.5, 2.0, 3.0};
  std::vector<double> slope_radii_arcsec{0.03, 0.05, 0.1, 0.2, 0.5, 1.0};
  double inner_radius_arcsec = 0.3;  // "inner axis ratio"
  double outer_radius_arcsec = 3.0;  // twist measured from inner to outer
};

struct Isophote {
  double radius_arcsec;  // circularised sqrt(a b) reached
  double level;          // kappa on the contour
  double axis_ratio;
  double position_angle_deg;  // major axis, ccw from +x, in (-90, 90]
};

struct ProjectionTargets {
  std::optional<double> einstein_radius_arcsec;
  double stellar_mass_fraction_inside;  // projected, inside stellar_fraction_radius
  std::optional<double> stars_equal_dark_radius_arcsec;  // azimuthal means cross
  double central_kappa_stars, central_kappa_dark;
  std::optional<double> core_radius_total_arcsec, core_radius_stars_arcsec;
  std::vector<std::pair<double, double>> log_slopes_total;  // (r, d ln kappa / d ln r)
  std::vector<Isophote> stars_isophotes, total_isophotes;
  double inner_axis_ratio_stars = 0.0, inner_axis_ratio_total = 0.0;
  double twist_stars_deg = 0.0, twist_total_deg = 0.0;  // PA(inner) - PA(outer), wrapped
};

ProjectionTargets measure_projection(const KappaField& field, const TargetSettings& settings);
io::Json to_json(const ProjectionTargets& targets, const TargetSettings& settings);

// Host m200 and r200 from particles: the sorted cumulative mass of all species about the
// origin against 200 rho_crit (4/3) pi r^3. Empty when the particles end inside r200 (a
// galaxy cut to its inner 100 kpc): the mean density never falls below 200 rho_crit.
std::optional<Overdensity> m200_of_particles(const Particles& particles, double rho_crit_msun_per_kpc3);

// One isophote (exposed for tests).
std::optional<Isophote> isophote_at(const std::function<double(double, double)>& kappa,
                                    double radius_arcsec, const TargetSettings& settings);

}  // namespace sublens::particles
