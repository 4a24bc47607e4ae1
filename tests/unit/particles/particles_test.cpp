// Tests of lib/particles against independent truth: brute-force line-of-sight integrals,
// reference/galaxy-model.json's projected Gaussians and measurements, reference kernel
// tables (cosmology-nfw.json), brute-force neighbour search, and particle noise scaling.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "io/fits.hpp"
#include "particles/galaxy_model.hpp"
#include "particles/kappa_map.hpp"
#include "particles/kernel.hpp"
#include "particles/particle_table.hpp"
#include "particles/sampling.hpp"
#include "particles/smoothing.hpp"
#include "particles/targets.hpp"
#include "support/test_support.hpp"

namespace sublens::particles {
namespace {

using sublens::testing::IsClose;
using sublens::testing::ScratchDir;
using sublens::testing::shared_reference;

nlohmann::json load(const std::string& name) {
  std::ifstream in(shared_reference(name));
  if (!in) ADD_FAILURE() << "cannot open " << shared_reference(name);
  return nlohmann::json::parse(in);
}

// The reference design, converted from its JSON conventions (sigma_kpc = major, p, q ratios).
GalaxyModel reference_model(const nlohmann::json& ref) {
  GalaxyModel model;
  for (const auto& c : ref["components"]) {
    Gaussian3D g;
    g.species = c["species"] == "dm" ? Species::kDark : Species::kStars;
    g.mass_msun = c["mass_Msun"];
    const double a = c["sigma_kpc"];
    g.sigma_kpc = Eigen::Vector3d(a, a * c["p"].get<double>(), a * c["q"].get<double>());
    g.euler_zxz_deg = Eigen::Vector3d(c["euler_zxz_deg"][0].get<double>(),
                                      c["euler_zxz_deg"][1].get<double>(),
                                      c["euler_zxz_deg"][2].get<double>());
    model.components.push_back(g);
  }
  return model;
}

LineOfSight reference_sight(const nlohmann::json& ref, int index) {
  const auto& l = ref["lines_of_sight"][index];
  return {l["name"], l["theta_deg"], l["phi_deg"], l["roll_deg"]};
}

TEST(ParticlesProjection, MatchesBruteForceLineOfSightIntegral) {
  const auto ref = load("galaxy-model.json");
  const GalaxyModel model = reference_model(ref);
  for (int los_index : {0, 1}) {
    const LineOfSight los = reference_sight(ref, los_index);
    const ProjectedModel projected(model, los);
    const Eigen::Vector3d n = los.direction(), ex = los.sky_x(), ey = los.sky_y();
    // Orthonormal, right-handed sky basis.
    EXPECT_NEAR(ex.dot(ey), 0.0, 1e-14);
    EXPECT_NEAR((ex.cross(ey) - n).norm(), 0.0, 1e-14);
    for (const auto& [x, y] : std::vector<std::pair<double, double>>{{0.0, 0.0}, {0.7, -0.3}, {3.0, 2.0}, {-12.0, 5.0}}) {
      // Stars only: dispersions up to ~100 kpc, so a trapezoid over |z| < 2000 kpc on a
      // log-spaced grid is converged. Independent of the covariance algebra.
      double integral = 0.0, previous_z = 0.0;
      const Eigen::Vector3d base = x * ex + y * ey;
      double previous = 2.0 * model.density(base, Species::kStars);
      for (double z = 1e-4; z < 2000.0; z *= 1.002) {
        const double value = model.density(base + z * n, Species::kStars) +
                             model.density(base - z * n, Species::kStars);
        integral += 0.5 * (value + previous) * (z - previous_z);
        previous = value;
        previous_z = z;
      }
      EXPECT_TRUE(IsClose(projected.surface_density(x, y, Species::kStars), integral, 2e-5))
          << "los " << los_index << " at " << x << "," << y;
    }
  }
}

TEST(ParticlesProjection, MatchesReferenceProjectedGaussians) {
  const auto ref = load("galaxy-model.json");
  const GalaxyModel model = reference_model(ref);
  const double kpc_per_arcsec = ref["cosmology"]["kpc_per_arcsec"];
  const double sigma_crit = ref["cosmology"]["sigma_crit_Msun_per_kpc2"];
  const char* names[] = {"proj1_pointy", "proj2_round"};
  for (int los_index : {0, 1}) {
    const ProjectedModel projected(model, reference_sight(ref, los_index));
    const auto& expected = ref["projected_components"][names[los_index]];
    ASSERT_EQ(expected.size(), projected.components().size());
    for (std::size_t j = 0; j < expected.size(); ++j) {
      const ProjectedGaussian& g = projected.components()[j];
      const double kappa0 = g.central_surface_density() / sigma_crit;
      EXPECT_TRUE(IsClose(kappa0, expected[j]["kappa0"], 1e-3, 2e-6)) << j;
      EXPECT_TRUE(IsClose(g.sigma_major_kpc() / kpc_per_arcsec, expected[j]["sigma_major_arcsec"], 1e-5, 1e-6)) << j;
      EXPECT_TRUE(IsClose(g.axis_ratio(), expected[j]["axis_ratio"], 1e-5, 1e-6)) << j;
      if (g.axis_ratio() < 0.999) {
        double dpa = g.position_angle_deg() - expected[j]["pa_deg"].get<double>();
        dpa = std::remainder(dpa, 180.0);
        EXPECT_NEAR(dpa, 0.0, 1e-3) << j;
      }
    }
  }
}

TEST(ParticlesTargets, ReproduceReferenceMeasurements) {
  const auto ref = load("galaxy-model.json");
  const GalaxyModel model = reference_model(ref);
  const LensUnits units{ref["cosmology"]["kpc_per_arcsec"], ref["cosmology"]["sigma_crit_Msun_per_kpc2"]};
  TargetSettings settings;
  settings.angles = 180;
  settings.isophote_radii_arcsec = {0.3, 1.0, 3.0};
  const char* names[] = {"proj1_pointy", "proj2_round"};
  for (int los_index : {0, 1}) {
    const auto& m = ref["measurements"][names[los_index]];
    const ProjectionTargets t =
        measure_projection(field_of_model(model, reference_sight(ref, los_index), units), settings);
    ASSERT_TRUE(t.einstein_radius_arcsec.has_value());
    EXPECT_TRUE(IsClose(*t.einstein_radius_arcsec, m["theta_E_arcsec"], 2e-4));
    EXPECT_TRUE(IsClose(*t.stars_equal_dark_radius_arcsec, m["r_cross_stars_eq_dm_arcsec"], 2e-3));
    // Reference isophotes at r = 0.3, 1, 3 (indices 1, 4, 7 of its list).
    const int index[] = {1, 4, 7};
    ASSERT_EQ(t.stars_isophotes.size(), 3u);
    for (int k = 0; k < 3; ++k) {
      EXPECT_TRUE(IsClose(t.stars_isophotes[k].axis_ratio, m["stars_isodensity"]["q"][index[k]], 2e-3));
      EXPECT_NEAR(t.stars_isophotes[k].position_angle_deg, m["stars_isodensity"]["pa"][index[k]].get<double>(), 0.1);
    }
  }
}

TEST(ParticlesModel, SphereMassAndM200) {
  // Spherical Gaussian: M(<r) = M [erf(r/(s sqrt2)) - sqrt(2/pi) (r/s) exp(-r^2/(2 s^2))].
  GalaxyModel model;
  Gaussian3D g;
  g.mass_msun = 1e12;
  g.sigma_kpc = Eigen::Vector3d(50.0, 50.0, 50.0);
  model.components.push_back(g);
  for (double r : {10.0, 50.0, 120.0}) {
    const double x = r / 50.0;
    const double exact = 1e12 * (std::erf(x / std::numbers::sqrt2) -
                                 std::sqrt(2.0 / std::numbers::pi) * x * std::exp(-0.5 * x * x));
    EXPECT_TRUE(IsClose(model.mass_in_sphere(r), exact, 1e-10));
  }
  // Triaxial, tilted: compare with a fine 3-D midpoint sum inside the sphere.
  model.components[0].sigma_kpc = Eigen::Vector3d(3.0, 2.0, 1.0);
  model.components[0].euler_zxz_deg = Eigen::Vector3d(30.0, 40.0, 50.0);
  const double r = 2.5;
  const int n = 160;
  double sum = 0.0;
  const double step = 2.0 * r / n;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector3d x(-r + (i + 0.5) * step, -r + (j + 0.5) * step, -r + (k + 0.5) * step);
        if (x.norm() < r) sum += model.density(x) * step * step * step;
      }
  EXPECT_TRUE(IsClose(model.mass_in_sphere(r), sum, 3e-3));
  // m200 definition holds at the returned radius.
  const Overdensity o = m200_of_model(model, 127.35);
  EXPECT_TRUE(IsClose(o.m200_msun, 200.0 * 127.35 * 4.0 / 3.0 * std::numbers::pi * std::pow(o.r200_kpc, 3), 1e-9));
}

TEST(ParticlesModel, M200FromParticlesMatchesTheModel) {
  GalaxyModel model;
  Gaussian3D halo;
  halo.mass_msun = 1e13;
  halo.sigma_kpc = Eigen::Vector3d(250.0, 220.0, 200.0);
  halo.euler_zxz_deg = Eigen::Vector3d(10.0, 20.0, 30.0);
  model.components.push_back(halo);
  const Overdensity exact = m200_of_model(model, 127.35);
  const Particles drawn = draw_particles(model, {200000}, 4, 2);
  const std::optional<Overdensity> sampled = m200_of_particles(drawn, 127.35);
  ASSERT_TRUE(sampled.has_value());
  // Poisson scatter of the enclosed count (~1e5 particles) is ~0.3%; r200 moves a third of that.
  EXPECT_TRUE(IsClose(sampled->m200_msun, exact.m200_msun, 0.015));
  EXPECT_TRUE(IsClose(sampled->r200_kpc, exact.r200_kpc, 0.005));
  // Cut at a third of r200 (a galaxy's inner region alone), the mean density stays above
  // 200 rho_crit to the last particle: no m200, rather than a wrong one.
  Particles inner;
  for (std::size_t i = 0; i < drawn.size(); ++i) {
    if (std::hypot(drawn.x[i], drawn.y[i], drawn.z[i]) > exact.r200_kpc / 3) continue;
    inner.x.push_back(drawn.x[i]), inner.y.push_back(drawn.y[i]), inner.z.push_back(drawn.z[i]);
    inner.mass.push_back(drawn.mass[i]), inner.type.push_back(drawn.type[i]);
  }
  ASSERT_GT(inner.size(), 1000u);
  EXPECT_FALSE(m200_of_particles(inner, 127.35).has_value());
}

TEST(ParticlesKernel, ProjectedBSplineIsNormalisedAndMatchesReferenceTables) {
  const auto ref = load("cosmology-nfw.json")["glamer_particle_kernel"];
  const ProjectedKernel projected(KernelKind::kProjectedBSpline3D);
  const ProjectedKernel glamer(KernelKind::kGlamer2D);
  EXPECT_TRUE(IsClose(projected.at(0.0), 1.5 / std::numbers::pi, 1e-10));
  for (std::size_t i = 0; i < ref["q_over_size"].size(); ++i) {
    const double q = ref["q_over_size"][i];
    EXPECT_TRUE(IsClose(projected.at(q), ref["projected_3D_M4_Sigma_times_size2_over_mass"][i], 2e-4, 1e-6)) << q;
    EXPECT_TRUE(IsClose(glamer.at(q), ref["Sigma_times_size2_over_mass"][i], 1e-4, 1e-7)) << q;
  }
  // int F(q) 2 pi q dq = 1 by Simpson's rule on the table and on the definition.
  for (const ProjectedKernel* k : {&projected, &glamer}) {
    const int n = 4000;
    double table = 0.0, exact = 0.0;
    for (int i = 0; i <= n; ++i) {
      const double q = 2.0 * i / n;
      const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
      table += w * k->at(q) * 2.0 * std::numbers::pi * q;
      exact += w * k->exact(q) * 2.0 * std::numbers::pi * q;
    }
    EXPECT_TRUE(IsClose(table * (2.0 / n) / 3.0, 1.0, 1e-5));
    EXPECT_TRUE(IsClose(exact * (2.0 / n) / 3.0, 1.0, 1e-7));
  }
  // Line-of-sight projection by an independent midpoint rule of the 3-D kernel w/(pi h^3).
  for (double q : {0.1, 0.9, 1.3, 1.9}) {
    double sum = 0.0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
      const double z = -2.0 + 4.0 * (i + 0.5) / n;
      sum += cubic_spline(std::sqrt(q * q + z * z)) * 4.0 / n;
    }
    EXPECT_TRUE(IsClose(projected.exact(q), sum / std::numbers::pi, 1e-7)) << q;
  }
}

TEST(ParticlesSmoothing, KdTreeMatchesBruteForce) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  const int n = 600;
  std::vector<double> xyz(3 * n);
  for (auto& v : xyz) v = normal(rng);
  for (int k : {8, 64}) {
    const auto fast = kth_neighbour_distances(xyz, k, 2, "test");
    for (int i = 0; i < n; ++i) {
      std::vector<double> d;
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        const double dx = xyz[3 * i] - xyz[3 * j], dy = xyz[3 * i + 1] - xyz[3 * j + 1],
                     dz = xyz[3 * i + 2] - xyz[3 * j + 2];
        d.push_back(std::sqrt(dx * dx + dy * dy + dz * dz));
      }
      std::nth_element(d.begin(), d.begin() + (k - 1), d.end());
      ASSERT_TRUE(IsClose(fast[i], d[k - 1], 1e-14)) << "k " << k << " point " << i;
    }
  }
}

TEST(ParticlesSmoothing, TooFewParticlesIsAnInputError) {
  std::vector<double> xyz(3 * 8, 0.0);
  for (int i = 0; i < 8; ++i) xyz[3 * i] = i;
  EXPECT_THROW(kth_neighbour_distances(xyz, 8, 1, "eight points"), core::InputError);
  EXPECT_NO_THROW(kth_neighbour_distances(xyz, 7, 1, "eight points"));
}

GalaxyModel two_blob_model() {
  GalaxyModel model;
  Gaussian3D stars;
  stars.species = Species::kStars;
  stars.mass_msun = 1e11;
  stars.sigma_kpc = Eigen::Vector3d(2.0, 1.2, 0.8);
  stars.euler_zxz_deg = Eigen::Vector3d(20.0, 50.0, 10.0);
  Gaussian3D dark;
  dark.species = Species::kDark;
  dark.mass_msun = 3e11;
  dark.sigma_kpc = Eigen::Vector3d(6.0, 5.0, 4.0);
  dark.euler_zxz_deg = Eigen::Vector3d(-30.0, 20.0, 70.0);
  model.components = {stars, dark};
  return model;
}

TEST(ParticlesSampling, DeterministicAcrossThreadsAndRightMoments) {
  const GalaxyModel model = two_blob_model();
  const std::vector<std::size_t> counts{200000, 1000};
  const Particles one = draw_particles(model, counts, 11, 1);
  const Particles two = draw_particles(model, counts, 11, 2);
  ASSERT_EQ(one.size(), two.size());
  EXPECT_EQ(one.x, two.x);
  EXPECT_EQ(one.z, two.z);
  const Particles other = draw_particles(model, counts, 12, 1);
  EXPECT_NE(one.x, other.x);
  // Sample covariance of the stars against S (standard error ~ sigma^2 sqrt(2/N)).
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < counts[0]; ++i) {
    const Eigen::Vector3d x(one.x[i], one.y[i], one.z[i]);
    c += x * x.transpose();
  }
  c /= static_cast<double>(counts[0]);
  const Eigen::Matrix3d s = model.components[0].covariance();
  EXPECT_LT((c - s).cwiseAbs().maxCoeff(), 5.0 * 4.0 * std::sqrt(2.0 / counts[0]));
  EXPECT_TRUE(IsClose(one.total_mass(Species::kStars), 1e11, 1e-12));
}

TEST(ParticlesSampling, CountsFollowRefinement) {
  GalaxyModel model = two_blob_model();
  model.star_sampling = {1e6, 1e300};
  model.dark_sampling = {1e6, 2.0};  // dark sigma_sph ~ 4.93 kpc -> particles 6x heavier
  const auto counts = particle_counts(model, {});
  EXPECT_EQ(counts[0], 100000u);
  const double widening = std::cbrt(6.0 * 5.0 * 4.0) / 2.0;
  EXPECT_NEAR(static_cast<double>(counts[1]), 3e5 / (widening * widening), 1.0);
  const auto scaled = particle_counts(model, {std::size_t{5000}, std::nullopt});
  EXPECT_NEAR(static_cast<double>(scaled[0] + scaled[1]), 5000.0, 2.0);
  EXPECT_THROW(particle_counts(model, {std::nullopt, 0.0}), core::InputError);
}

// A particle map against the exact projection: mean squared error and the mean particle-noise
// variance that the same particles predict (kappa_variance_of_particles), where kappa > 30% of
// the peak.
struct MapError {
  double mean_squared_error;
  double mean_predicted_variance;
  double rms_relative_error;
};
MapError map_error(std::size_t n_stars, std::uint64_t seed) {
  const GalaxyModel model = two_blob_model();
  const Particles p = draw_particles(model, {n_stars, n_stars}, seed, 2);
  const auto h = smoothing_lengths(p, {}, 2, "test");
  const LensUnits units{3.4, 2.75e9};
  const MapGrid grid{40, 40, 0.05};
  const LineOfSight los{"t", 60.0, 30.0, 10.0};
  const io::Image kappa = kappa_of_particles(p, h, Species::kStars, los, units, grid, {}, 2);
  const io::Image variance =
      kappa_variance_of_particles(p, h, Species::kStars, los, units, grid, {}, 2);
  const KappaMaps exact = kappa_maps_of_model(model, los, units, grid);
  double peak = 0.0;
  for (int iy = 0; iy < grid.ny; ++iy)
    for (int ix = 0; ix < grid.nx; ++ix) peak = std::max(peak, exact.stars(iy, ix));
  MapError e{0.0, 0.0, 0.0};
  int count = 0;
  for (int iy = 0; iy < grid.ny; ++iy)
    for (int ix = 0; ix < grid.nx; ++ix) {
      if (exact.stars(iy, ix) < 0.3 * peak) continue;
      e.mean_squared_error += std::pow(kappa(iy, ix) - exact.stars(iy, ix), 2);
      e.mean_predicted_variance += variance(iy, ix);
      e.rms_relative_error += std::pow(kappa(iy, ix) / exact.stars(iy, ix) - 1.0, 2);
      ++count;
    }
  e.mean_squared_error /= count;
  e.mean_predicted_variance /= count;
  e.rms_relative_error = std::sqrt(e.rms_relative_error / count);
  return e;
}

TEST(ParticlesKappaMap, ConvergesToAnalyticLikeParticleNoise) {
  // With k-th-neighbour smoothing the kernels shrink as N grows, so the noise per pixel falls
  // like N^(-1/6) (about k L / h kernels overlap a line of sight), not N^(-1/2): the test is
  // that the error is the particle noise the particles themselves predict, at every N, and
  // that it falls as that noise does.
  const MapError coarse = map_error(4000, 1);
  const MapError fine = map_error(64000, 1);
  for (const MapError& e : {coarse, fine}) {
    const double ratio = e.mean_squared_error / e.mean_predicted_variance;
    EXPECT_GT(ratio, 0.5) << e.mean_squared_error << " vs " << e.mean_predicted_variance;
    EXPECT_LT(ratio, 2.0) << e.mean_squared_error << " vs " << e.mean_predicted_variance;
  }
  const double predicted_drop = std::sqrt(coarse.mean_predicted_variance / fine.mean_predicted_variance);
  const double measured_drop = coarse.rms_relative_error / fine.rms_relative_error;
  EXPECT_GT(predicted_drop, 1.3);
  EXPECT_TRUE(IsClose(measured_drop, predicted_drop, 0.3)) << coarse.rms_relative_error << " -> "
                                                           << fine.rms_relative_error;
}

TEST(ParticlesKappaMap, ConservesMassForAnyPixelScale) {
  GalaxyModel model = two_blob_model();
  model.components.resize(1);
  model.components[0].sigma_kpc = Eigen::Vector3d(0.3, 0.2, 0.1);
  const Particles p = draw_particles(model, {3000}, 5, 1);
  const auto h = smoothing_lengths(p, {}, 1, "test");
  const LensUnits units{3.4, 2.75e9};
  const LineOfSight los{"t", 0.0, 0.0, 0.0};
  // Kernels from much narrower to much wider than a pixel.
  for (double scale : {0.002, 0.02, 0.1}) {
    const MapGrid grid{static_cast<int>(2.0 / scale), static_cast<int>(2.0 / scale), scale};
    for (KernelKind kind : {KernelKind::kProjectedBSpline3D, KernelKind::kGlamer2D}) {
      const io::Image kappa = kappa_of_particles(p, h, Species::kStars, los, units, grid, {kind, 3.0}, 1);
      double kappa_sum = 0.0;  // (a plain loop: Eigen's AVX-512 reduction trips a GCC 12 warning)
      for (int iy = 0; iy < grid.ny; ++iy)
        for (int ix = 0; ix < grid.nx; ++ix) kappa_sum += kappa(iy, ix);
      const double mass = kappa_sum * scale * scale * units.kpc_per_arcsec * units.kpc_per_arcsec *
                          units.sigma_crit_msun_per_kpc2;
      EXPECT_TRUE(IsClose(mass, 1e11, 2e-3)) << "pixel " << scale << " kernel " << kernel_name(kind);
    }
  }
}

TEST(ParticlesKappaMap, CoarseLevelsAgreeWithDirectSum) {
  // Dark matter with kernels from a pixel to far beyond the grid: nested coarse levels
  // against every kernel sampled on the fine grid.
  const GalaxyModel model = two_blob_model();
  const Particles p = draw_particles(model, {2000, 20000}, 9, 2);
  const auto h = smoothing_lengths(p, {}, 2, "test");
  const LensUnits units{3.4, 2.75e9};
  const MapGrid grid{60, 50, 0.03};
  const LineOfSight los{"t", 30.0, 70.0, 0.0};
  MapSettings direct;
  direct.min_support_pixels = 1e9;
  const io::Image fast = kappa_of_particles(p, h, Species::kDark, los, units, grid, {}, 2);
  const io::Image slow = kappa_of_particles(p, h, Species::kDark, los, units, grid, direct, 2);
  double worst = 0.0;
  for (int iy = 0; iy < grid.ny; ++iy)
    for (int ix = 0; ix < grid.nx; ++ix)
      worst = testing::worst_of(worst, std::abs(fast(iy, ix) / slow(iy, ix) - 1.0));
  EXPECT_LT(worst, 2e-3);
  EXPECT_GT(worst, 0.0);  // the levels were used
}

TEST(ParticlesTargets, IsophoteOfAnEllipticalGaussian) {
  const double q = 0.6, pa = 35.0, t = pa * std::numbers::pi / 180.0;
  auto kappa = [&](double x, double y) {
    const double u = x * std::cos(t) + y * std::sin(t), v = -x * std::sin(t) + y * std::cos(t);
    return std::exp(-0.5 * (u * u + v * v / (q * q)));
  };
  TargetSettings settings;
  const auto iso = isophote_at(kappa, 0.8, settings);
  ASSERT_TRUE(iso.has_value());
  EXPECT_TRUE(IsClose(iso->axis_ratio, q, 1e-6));
  EXPECT_NEAR(iso->position_angle_deg, pa, 1e-4);
  EXPECT_TRUE(IsClose(iso->radius_arcsec, 0.8, 1e-3));
}

Particles small_table() {
  Particles p;
  for (int i = 0; i < 100; ++i) {
    p.x.push_back(i * 0.1);
    p.y.push_back(std::sin(i));
    p.z.push_back(std::cos(i));
    p.mass.push_back(1e5);
    p.type.push_back(i % 2 ? 4 : 0);
  }
  return p;
}

TEST(ParticlesTable, RoundTripAndBadInput) {
  ScratchDir dir;
  const io::Provenance provenance = io::Provenance::for_tool("test", 0, nullptr);
  Particles p = small_table();
  write_particles(dir.file("ok.fits"), p, provenance);
  const Particles back = read_particles(dir.file("ok.fits"), "ok.fits");
  EXPECT_EQ(back.x, p.x);
  EXPECT_EQ(back.type, p.type);
  EXPECT_TRUE(back.smoothing.empty());

  Particles nan = p;
  nan.y[7] = std::nan("");
  EXPECT_THROW(write_particles(dir.file("nan.fits"), nan, provenance), core::DataError);
  EXPECT_FALSE(std::filesystem::exists(dir.file("nan.fits")));
  Particles zero = p;
  zero.mass[3] = 0.0;
  EXPECT_THROW(validate_particles(zero, "zero"), core::DataError);

  // A table written without MASS, and one with a NaN position, through the raw FITS writer.
  auto raw = [&](const std::string& name, bool with_mass, double x0) {
    io::Table table;
    table.columns.push_back({"X", "kpc", p.x, false});
    table.columns.back().values[0] = x0;
    table.columns.push_back({"Y", "kpc", p.y, false});
    table.columns.push_back({"Z", "kpc", p.z, false});
    if (with_mass) table.columns.push_back({"MASS", "Msun", p.mass, false});
    table.columns.push_back({"TYPE", "", std::vector<double>(p.type.begin(), p.type.end()), true});
    io::FitsWriter writer(dir.file(name), provenance);
    writer.add_table("PARTICLES", table);
    writer.close();
  };
  raw("nomass.fits", false, 0.0);
  raw("nanpos.fits", true, std::nan(""));
  EXPECT_THROW(read_particles(dir.file("nomass.fits"), "nomass.fits"), core::DataError);
  EXPECT_THROW(read_particles(dir.file("nanpos.fits"), "nanpos.fits"), core::DataError);
  try {
    read_particles(dir.file("nomass.fits"), "nomass.fits");
  } catch (const core::DataError& e) {
    EXPECT_NE(std::string(e.what()).find("MASS"), std::string::npos) << e.what();
  }
}

TEST(ParticlesLineOfSight, ZeroLengthIsAnInputErrorAndAxesAreRecovered) {
  EXPECT_THROW(LineOfSight::from_vector(Eigen::Vector3d(0, 0, 0), 0.0, "--line-of-sight"), core::InputError);
  EXPECT_THROW(LineOfSight::from_vector(Eigen::Vector3d(std::nan(""), 0, 1), 0.0, "--line-of-sight"), core::InputError);
  const LineOfSight los = LineOfSight::from_vector(Eigen::Vector3d(1.0, 2.0, -0.5), 25.0, "v");
  EXPECT_NEAR((los.direction() - Eigen::Vector3d(1.0, 2.0, -0.5).normalized()).norm(), 0.0, 1e-14);
  // Along +z the sky is the galaxy's (y, -x) plane rotated by the roll: ex0 = +y.
  const LineOfSight z = LineOfSight::from_vector(Eigen::Vector3d(0, 0, 3), 0.0, "z");
  EXPECT_NEAR((z.sky_x() - Eigen::Vector3d(0, 1, 0)).norm(), 0.0, 1e-14);
}

}  // namespace
}  // namespace sublens::particles
