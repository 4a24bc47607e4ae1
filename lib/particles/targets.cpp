#include "particles/targets.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Cholesky>

#include "core/error.hpp"

namespace sublens::particles {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

double wrap_half_turn(double angle_deg) {
  while (angle_deg > 90.0) angle_deg -= 180.0;
  while (angle_deg <= -90.0) angle_deg += 180.0;
  return angle_deg;
}

double azimuthal_mean(const std::function<double(double, double)>& f, double r, int angles) {
  if (r <= 0.0) return f(0.0, 0.0);
  double sum = 0.0;
  for (int k = 0; k < angles; ++k) {
    const double t = 2.0 * std::numbers::pi * (k + 0.5) / angles;
    sum += f(r * std::cos(t), r * std::sin(t));
  }
  return sum / angles;
}

// Local logarithmic slope of the azimuthal mean from points a factor `ratio` either side.
double log_slope(const std::function<double(double, double)>& f, double r, int angles) {
  constexpr double ratio = 1.1;
  const double outer = azimuthal_mean(f, r * ratio, angles);
  const double inner = azimuthal_mean(f, r / ratio, angles);
  return std::log(outer / inner) / (2.0 * std::log(ratio));
}

std::optional<double> core_radius(const std::function<double(double, double)>& f, int angles,
                                  double max_radius) {
  // Geometric search from 0.01 arcsec in 2% steps for the first slope <= -1/2.
  double previous_r = 0.01, previous_slope = log_slope(f, previous_r, angles);
  if (!(previous_slope > -0.5)) return std::nullopt;
  for (double r = previous_r * 1.02; r < max_radius; r *= 1.02) {
    const double slope = log_slope(f, r, angles);
    if (!std::isfinite(slope)) return std::nullopt;
    if (slope <= -0.5) {
      const double t = (previous_slope + 0.5) / (previous_slope - slope);
      return std::exp(std::log(previous_r) + t * (std::log(r) - std::log(previous_r)));
    }
    previous_r = r;
    previous_slope = slope;
  }
  return std::nullopt;
}

}  // namespace

KappaField field_of_model(const GalaxyModel& model, const LineOfSight& los,
                          const LensUnits& units) {
  auto projected = std::make_shared<ProjectedModel>(model, los);
  const double a = units.kpc_per_arcsec, sc = units.sigma_crit_msun_per_kpc2;
  KappaField field;
  field.stars = [projected, a, sc](double x, double y) {
    return projected->surface_density(x * a, y * a, Species::kStars) / sc;
  };
  field.dark = [projected, a, sc](double x, double y) {
    return projected->surface_density(x * a, y * a, Species::kDark) / sc;
  };
  return field;
}

KappaField field_of_maps(const KappaMaps& maps, const MapGrid& grid) {
  auto bilinear = [grid](const io::Image& image) {
    return [&image, grid](double x, double y) {
      const double fx = x / grid.pixel_scale_arcsec + 0.5 * (grid.nx - 1);
      const double fy = y / grid.pixel_scale_arcsec + 0.5 * (grid.ny - 1);
      if (!(fx >= 0.0 && fy >= 0.0 && fx <= grid.nx - 1 && fy <= grid.ny - 1)) {
        return std::numeric_limits<double>::quiet_NaN();
      }
      const int ix = std::min(static_cast<int>(fx), std::max(grid.nx - 2, 0));
      const int iy = std::min(static_cast<int>(fy), std::max(grid.ny - 2, 0));
      const double tx = fx - ix, ty = fy - iy;
      const int jx = std::min(ix + 1, grid.nx - 1), jy = std::min(iy + 1, grid.ny - 1);
      return (1 - ty) * ((1 - tx) * image(iy, ix) + tx * image(iy, jx)) +
             ty * ((1 - tx) * image(jy, ix) + tx * image(jy, jx));
    };
  };
  return {bilinear(maps.stars), bilinear(maps.dark)};
}

std::optional<Isophote> isophote_at(const std::function<double(double, double)>& kappa,
                                    double radius, const TargetSettings& settings) {
  const int n = settings.angles;
  double level = azimuthal_mean(kappa, radius, n);
  const double slope = log_slope(kappa, radius, n);
  if (!std::isfinite(level) || !(level > 0.0) || !(slope < 0.0)) return std::nullopt;
  Isophote result{};
  // Three level corrections: ln level moves by slope * ln(r_wanted / r_got).
  for (int iteration = 0; iteration < 4; ++iteration) {
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    for (int k = 0; k < n; ++k) {
      const double t = 2.0 * std::numbers::pi * (k + 0.5) / n;
      const double c = std::cos(t), s = std::sin(t);
      // First crossing outward in steps of radius/40, then bisection.
      const double step = radius / 40.0;
      double inside = 0.0, outside = -1.0;
      for (double r = step; r < 6.0 * radius; r += step) {
        const double value = kappa(r * c, r * s);
        if (!std::isfinite(value)) return std::nullopt;
        if (value < level) {
          outside = r;
          break;
        }
        inside = r;
      }
      if (outside < 0.0) return std::nullopt;
      for (int b = 0; b < 40; ++b) {
        const double mid = 0.5 * (inside + outside);
        (kappa(mid * c, mid * s) >= level ? inside : outside) = mid;
      }
      const double r = 0.5 * (inside + outside);
      const Eigen::Vector3d row(r * r * c * c, r * r * c * s, r * r * s * s);
      normal += row * row.transpose();
      rhs += row;
    }
    const Eigen::Vector3d abc = normal.ldlt().solve(rhs);
    const double mean = 0.5 * (abc(0) + abc(2));
    const double half_diff = 0.5 * (abc(0) - abc(2));
    const double radius_term = std::hypot(half_diff, 0.5 * abc(1));
    const double small = mean - radius_term, large = mean + radius_term;
    if (!(small > 0.0)) return std::nullopt;
    const double major = 1.0 / std::sqrt(small), minor = 1.0 / std::sqrt(large);
    // The small eigenvalue's eigenvector is the major axis: angle of the quadratic form's
    // smallest curvature, 0.5 atan2(B, A - C) + 90 degrees.
    const double angle = 0.5 * std::atan2(abc(1), abc(0) - abc(2)) / kDegree + 90.0;
    result = {std::sqrt(major * minor), level, minor / major, wrap_half_turn(angle)};
    level *= std::exp(slope * std::log(radius / result.radius_arcsec));
  }
  return result;
}

ProjectionTargets measure_projection(const KappaField& field, const TargetSettings& s) {
  ProjectionTargets out{};
  const int steps = static_cast<int>(std::ceil(s.max_radius_arcsec / s.radial_step_arcsec));
  std::vector<double> radius(steps + 1), stars(steps + 1), dark(steps + 1);
  for (int k = 0; k <= steps; ++k) {
    radius[k] = k * s.radial_step_arcsec;
    stars[k] = azimuthal_mean(field.stars, radius[k], s.angles);
    dark[k] = azimuthal_mean(field.dark, radius[k], s.angles);
  }
  // Cumulative int kappa r dr by the trapezoid rule.
  std::vector<double> cum_stars(steps + 1, 0.0), cum_dark(steps + 1, 0.0);
  for (int k = 1; k <= steps; ++k) {
    const double h = radius[k] - radius[k - 1];
    cum_stars[k] = cum_stars[k - 1] + 0.5 * h * (stars[k] * radius[k] + stars[k - 1] * radius[k - 1]);
    cum_dark[k] = cum_dark[k - 1] + 0.5 * h * (dark[k] * radius[k] + dark[k - 1] * radius[k - 1]);
  }
  auto mean_inside = [&](int k) {
    return 2.0 * (cum_stars[k] + cum_dark[k]) / (radius[k] * radius[k]);
  };
  for (int k = 2; k <= steps && std::isfinite(mean_inside(k)); ++k) {
    if (mean_inside(k) <= 1.0) {
      if (mean_inside(k - 1) > 1.0) {
        const double t = (mean_inside(k - 1) - 1.0) / (mean_inside(k - 1) - mean_inside(k));
        out.einstein_radius_arcsec = radius[k - 1] + t * (radius[k] - radius[k - 1]);
      }
      break;
    }
  }
  auto index_at = [&](double r) {
    return std::clamp(static_cast<int>(std::lround(r / s.radial_step_arcsec)), 1, steps);
  };
  const int kf = index_at(s.stellar_fraction_radius_arcsec);
  out.stellar_mass_fraction_inside = cum_stars[kf] / (cum_stars[kf] + cum_dark[kf]);
  const int kc = index_at(s.central_radius_arcsec);
  out.central_kappa_stars = 2.0 * cum_stars[kc] / (radius[kc] * radius[kc]);
  out.central_kappa_dark = 2.0 * cum_dark[kc] / (radius[kc] * radius[kc]);
  for (int k = 1; k <= steps; ++k) {
    if (stars[k] <= dark[k]) {
      const double t = (stars[k - 1] - dark[k - 1]) / ((stars[k - 1] - dark[k - 1]) - (stars[k] - dark[k]));
      out.stars_equal_dark_radius_arcsec = radius[k - 1] + t * (radius[k] - radius[k - 1]);
      break;
    }
  }
  const auto total = [&field](double x, double y) { return field.total(x, y); };
  out.core_radius_total_arcsec = core_radius(total, s.angles, s.max_radius_arcsec);
  out.core_radius_stars_arcsec = core_radius(field.stars, s.angles, s.max_radius_arcsec);
  for (double r : s.slope_radii_arcsec) out.log_slopes_total.push_back({r, log_slope(total, r, s.angles)});
  for (double r : s.isophote_radii_arcsec) {
    if (auto iso = isophote_at(field.stars, r, s)) out.stars_isophotes.push_back(*iso);
    if (auto iso = isophote_at(total, r, s)) out.total_isophotes.push_back(*iso);
  }
  auto inner_outer = [&](const std::function<double(double, double)>& f, double& q, double& twist) {
    const auto inner = isophote_at(f, s.inner_radius_arcsec, s);
    const auto outer = isophote_at(f, s.outer_radius_arcsec, s);
    q = inner ? inner->axis_ratio : std::numeric_limits<double>::quiet_NaN();
    twist = inner && outer ? wrap_half_turn(inner->position_angle_deg - outer->position_angle_deg)
                           : std::numeric_limits<double>::quiet_NaN();
  };
  inner_outer(field.stars, out.inner_axis_ratio_stars, out.twist_stars_deg);
  inner_outer(total, out.inner_axis_ratio_total, out.twist_total_deg);
  return out;
}

io::Json to_json(const ProjectionTargets& t, const TargetSettings& s) {
  auto optional = [](const std::optional<double>& v) { return v ? io::Json(*v) : io::Json(); };
  auto number = [](double v) { return std::isfinite(v) ? io::Json(v) : io::Json(); };
  io::Json j;
  j["einstein_radius_arcsec"] = optional(t.einstein_radius_arcsec);
  j["stellar_mass_fraction_inside"] = {{"radius_arcsec", s.stellar_fraction_radius_arcsec},
                                       {"fraction", t.stellar_mass_fraction_inside}};
  j["stars_equal_dark_radius_arcsec"] = optional(t.stars_equal_dark_radius_arcsec);
  j["central_kappa"] = {{"radius_arcsec", s.central_radius_arcsec},
                        {"stars", t.central_kappa_stars},
                        {"dark", t.central_kappa_dark},
                        {"ratio_stars_dark", t.central_kappa_stars / t.central_kappa_dark}};
  j["core_radius_arcsec"] = {{"definition", "d ln kappa / d ln r = -1/2 (azimuthal mean)"},
                             {"total", optional(t.core_radius_total_arcsec)},
                             {"stars", optional(t.core_radius_stars_arcsec)}};
  io::Json slopes = io::Json::object();
  for (const auto& [r, slope] : t.log_slopes_total) slopes[core::to_string_exact(r)] = number(slope);
  j["log_slope_total"] = slopes;
  auto isophotes = [&](const std::vector<Isophote>& list) {
    io::Json a = io::Json::array();
    for (const auto& iso : list) {
      a.push_back({{"r_arcsec", iso.radius_arcsec},
                   {"level", iso.level},
                   {"q", iso.axis_ratio},
                   {"pa_deg", iso.position_angle_deg}});
    }
    return a;
  };
  j["stars_isophotes"] = isophotes(t.stars_isophotes);
  j["total_isophotes"] = isophotes(t.total_isophotes);
  j["inner_axis_ratio"] = {{"radius_arcsec", s.inner_radius_arcsec},
                           {"stars", number(t.inner_axis_ratio_stars)},
                           {"total", number(t.inner_axis_ratio_total)}};
  j["isophote_twist_deg"] = {{"from_arcsec", s.inner_radius_arcsec},
                             {"to_arcsec", s.outer_radius_arcsec},
                             {"stars", number(t.twist_stars_deg)},
                             {"total", number(t.twist_total_deg)}};
  return j;
}

std::optional<Overdensity> m200_of_particles(const Particles& p, double rho_crit) {
  std::vector<std::pair<double, double>> shells(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    shells[i] = {std::sqrt(p.x[i] * p.x[i] + p.y[i] * p.y[i] + p.z[i] * p.z[i]), p.mass[i]};
  }
  std::sort(shells.begin(), shells.end());
  const double target = 200.0 * rho_crit * 4.0 / 3.0 * std::numbers::pi;
  double mass = 0.0;
  for (std::size_t i = 0; i < shells.size(); ++i) {
    mass += shells[i].second;
    const double r = shells[i].first;
    // Mean density drops below 200 rho_crit for the last time: take the first particle
    // beyond which it stays below (scan from the centre; the central region is far denser).
    if (i > 64 && mass < target * r * r * r) return Overdensity{mass - shells[i].second, r};
  }
  return std::nullopt;
}

}  // namespace sublens::particles
