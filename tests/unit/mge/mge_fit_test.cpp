// MGE fit against known truth: noiseless maps made of known Gaussians (parameters recovered
// to 1e-3), the reference galaxy's exact stellar projection (relative error < 5%), the
// second-order cell average against brute-force averaging, and bad maps (clear errors).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include "mge/mge_fit.hpp"

#include <cmath>
#include <fstream>

#include "core/error.hpp"
#include "geometry/ellipse.hpp"
#include "io/atomic_output.hpp"
#include "io/fits.hpp"
#include "io/json.hpp"
#include "profiles/registry.hpp"
#include "support/test_support.hpp"

namespace sublens::mge {
namespace {

using sublens::testing::IsClose;

ConvergenceMap map_of(const GaussianExpansion& truth, int n, double pixel_scale) {
  io::Image image(n, n);
  for (int iy = 0; iy < n; ++iy)
    for (int ix = 0; ix < n; ++ix)
      image(iy, ix) = truth.convergence(io::pixel_offset(ix, n, pixel_scale),
                                        io::pixel_offset(iy, n, pixel_scale));
  return make_centred_map(image, pixel_scale, "test-map");
}

MgeStart start_from(const ConvergenceMap& map) {
  const MapMoments moments = map_moments(map);
  return {moments.centre_x, moments.centre_y, moments.q, moments.phi};
}

TEST(GaussianKernel, SecondOrderCellMeanMatchesBruteForce) {
  const Gaussian2D g{1.0, 0.4, 0.5, 30.0};
  const GaussianKernel kernel(g);
  // A 5 deg x 10% annular sector at radius 0.6 (a typical cell), averaged on a fine grid.
  const double r0 = 0.6, r1 = 0.66, t0 = 0.3, t1 = 0.3 + 5 * geometry::kDegree;
  double sum = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0, count = 0;
  for (int i = 0; i < 400; ++i) {
    for (int k = 0; k < 400; ++k) {
      const double r = r0 + (r1 - r0) * (i + 0.5) / 400, t = t0 + (t1 - t0) * (k + 0.5) / 400;
      const double x = r * std::cos(t), y = r * std::sin(t);
      const double w = r;  // area element
      sum += w * kernel.unit_value(x, y);
      sx += w * x, sy += w * y, sxx += w * x * x, sxy += w * x * y, syy += w * y * y;
      count += w;
    }
  }
  const double mx = sx / count, my = sy / count;
  const double exact = sum / count;
  const double taylor = kernel.unit_mean(mx, my, sxx / count - mx * mx, sxy / count - mx * my,
                                         syy / count - my * my);
  const double centroid = kernel.unit_value(mx, my);
  EXPECT_TRUE(IsClose(taylor, exact, 2e-5));
  EXPECT_GT(std::abs(centroid / exact - 1), 10 * std::abs(taylor / exact - 1));  // it matters
}

TEST(GaussianExpansion, CanonicalFormIsTheSameGaussian) {
  const Gaussian2D turned{2.0, 0.3, 1.0 / 0.6, 100.0};  // q > 1 and phi beyond 90
  const Gaussian2D c = canonical(turned);
  EXPECT_TRUE(IsClose(c.q, 0.6, 1e-14));
  EXPECT_GT(c.phi, -90.0);
  EXPECT_LE(c.phi, 90.0);
  for (double x : {-0.3, 0.1, 0.45})
    for (double y : {-0.2, 0.05, 0.33})
      EXPECT_TRUE(IsClose(GaussianKernel(c).unit_value(x, y), GaussianKernel(turned).unit_value(x, y), 1e-13));
  // Definition: kappa0 exp(-(q x'^2 + y'^2/q) / (2 sigma^2)) with x' on the major axis.
  const Gaussian2D g{1.5, 0.7, 0.4, 30.0};
  const double x = 0.5 * std::cos(30 * geometry::kDegree), y = 0.5 * std::sin(30 * geometry::kDegree);
  GaussianExpansion e{0, 0, {g}};
  EXPECT_TRUE(IsClose(e.convergence(x, y), 1.5 * std::exp(-0.4 * 0.25 / (2 * 0.49)), 1e-14));
  EXPECT_TRUE(IsClose(e.total_mass(), 2 * geometry::kPi * 1.5 * 0.49, 1e-14));
}

// Truth with a twist (angles change with sigma), an off-pixel centre, axis ratios 0.4-0.9.
GaussianExpansion twisted_truth() {
  GaussianExpansion truth;
  truth.centre_x = 0.013;
  truth.centre_y = -0.021;
  truth.gaussians = {{3.0, 0.08, 0.85, -60.0}, {1.2, 0.25, 0.45, -55.0},
                     {0.4, 0.7, 0.6, -40.0}, {0.08, 2.0, 0.8, -25.0}};
  return truth;
}

void expect_recovered(const GaussianExpansion& fit, const GaussianExpansion& truth, double rtol) {
  ASSERT_EQ(fit.gaussians.size(), truth.gaussians.size());
  EXPECT_NEAR(fit.centre_x, truth.centre_x, 1e-5);
  EXPECT_NEAR(fit.centre_y, truth.centre_y, 1e-5);
  for (std::size_t j = 0; j < truth.gaussians.size(); ++j) {
    const auto& f = fit.gaussians[j];
    const auto& t = truth.gaussians[j];
    EXPECT_TRUE(IsClose(f.kappa0, t.kappa0, rtol)) << "kappa0 of " << j;
    EXPECT_TRUE(IsClose(f.sigma, t.sigma, rtol)) << "sigma of " << j;
    EXPECT_TRUE(IsClose(f.q, t.q, rtol)) << "q of " << j;
    EXPECT_NEAR(f.phi, t.phi, rtol * 90.0) << "phi of " << j;
  }
}

TEST(MgeFit, RecoversKnownTwistedMgeFromNoiselessMap) {
  const GaussianExpansion truth = twisted_truth();
  const ConvergenceMap map = map_of(truth, 161, 0.05);  // 8" across
  const SectorPhotometry data = sector_photometry({map}, 0.0, 0.0);
  MgeFitSettings settings;
  settings.gaussians = 4;
  const MgeFitResult result = fit_mge(data, start_from(map), settings);
  expect_recovered(result.expansion, truth, 1e-3);
  EXPECT_LT(result.cell_errors.max, 1e-3);
  const RelativeErrorStats pixels = pixel_relative_errors(result.expansion, map, data.max_radius);
  EXPECT_LT(pixels.max, 1e-3);
}

TEST(MgeFit, JointFineAndCoarseMapsReachLargeRadius) {
  // A compact body plus a 12" envelope: the fine 6" map alone cannot see the envelope's
  // shape, a coarse 60" map adds it.
  GaussianExpansion truth;
  truth.gaussians = {{1.0, 0.3, 0.5, 20.0}, {0.2, 1.2, 0.7, 35.0}, {0.01, 12.0, 0.85, -30.0}};
  const ConvergenceMap fine = map_of(truth, 121, 0.05);
  const ConvergenceMap coarse = map_of(truth, 121, 0.5);
  const SectorPhotometry data = sector_photometry({coarse, fine}, 0.0, 0.0);
  EXPECT_NEAR(data.max_radius, 30.0, 1e-9);
  int coarse_cells = 0;
  for (const auto& cell : data.cells) {
    if (cell.map_index == 0) {
      ++coarse_cells;
      EXPECT_GT(cell.radius, 2.5);  // the fine map covers the inside
    }
  }
  EXPECT_GT(coarse_cells, 100);
  MgeFitSettings settings;
  settings.gaussians = 3;
  const MgeFitResult result = fit_mge(data, start_from(fine), settings);
  expect_recovered(result.expansion, truth, 1e-3);
}

TEST(MgeFit, AutomaticCountOnTheReferenceGalaxyStars) {
  // The worked galaxy's projection 1 stars are exactly 14 Gaussians (sigma_major, q, PA):
  // convert to this suite's circularised sigma = sigma_major sqrt(q) here, in the test.
  const io::JsonDocument doc = io::read_json(sublens::testing::shared_reference("galaxy-model.json"));
  GaussianExpansion truth;
  for (const auto& c : doc.root["projected_components"]["proj1_pointy"]) {
    if (c["species"] != "stars") continue;
    const double q = c["axis_ratio"].get<double>();
    truth.gaussians.push_back({c["kappa0"].get<double>(), c["sigma_major_arcsec"].get<double>() * std::sqrt(q),
                               q, c["pa_deg"].get<double>()});
  }
  ASSERT_EQ(truth.gaussians.size(), 14u);
  // 0.1" pixels over 12" and 0.8" pixels over 50": a realistic layout, kept small.
  const ConvergenceMap fine = map_of(truth, 121, 0.1);
  const ConvergenceMap coarse = map_of(truth, 125, 0.8);
  const SectorPhotometry data = sector_photometry({fine, coarse}, 0.0, 0.0);
  MgeFitSettings settings;
  settings.gaussians = 0;  // auto
  settings.auto_max_gaussians = 14;
  settings.fit_centre = false;
  const MgeFitResult result = fit_mge(data, start_from(fine), settings);
  EXPECT_LT(result.cell_errors.max, 0.05);  // the paper's criterion
  EXPECT_LT(result.cell_errors.median, 0.01);
  EXPECT_LE(result.expansion.gaussians.size(), 14u);
  EXPECT_GE(result.expansion.gaussians.size(), 5u);
  EXPECT_LT(pixel_relative_errors(result.expansion, fine, 6.0).max, 0.05);
  // Total mass inside the fitted region is what lensing cares about: within 1%.
  EXPECT_TRUE(IsClose(result.expansion.total_mass(), truth.total_mass(), 0.01));
}

TEST(MgeFit, WrittenModelIsTheRegistryMgeLens) {
  // The profile object mge-fit writes, read by the registry as a mass profile, has the
  // convergence of the fitted expansion: the output is directly a lens.
  const GaussianExpansion truth = twisted_truth();
  const io::Json profile = expansion_to_profile_json(truth);
  const profiles::ProfileSpec spec = profiles::parse_profile_spec(io::JsonNode(profile, "mge.json", "mass[0]"));
  const auto lens = profiles::make_mass_profile(spec, profiles::ProfileContext{});
  for (double x : {-1.3, -0.2, 0.0, 0.37, 2.1}) {
    for (double y : {-0.8, 0.011, 0.5}) {
      double kappa = 0;
      lens->add_convergence(&x, &y, 1, &kappa);
      EXPECT_TRUE(IsClose(kappa, truth.convergence(x, y), 1e-12)) << x << ", " << y;
    }
  }
  const GaussianExpansion back = expansion_from_profile_json(io::JsonNode(profile, "mge.json", "mass[0]"));
  ASSERT_EQ(back.gaussians.size(), truth.gaussians.size());
  EXPECT_EQ(back.gaussians[2].phi, truth.gaussians[2].phi);
}

TEST(MgeFit, NegativePixelInsideFittedRegionIsADataError) {
  GaussianExpansion truth{0, 0, {{1.0, 0.5, 0.7, 0.0}}};
  ConvergenceMap map = map_of(truth, 41, 0.1);
  map.values(22, 25) = -1e-3;
  try {
    sector_photometry({map}, 0.0, 0.0);
    FAIL() << "no error";
  } catch (const core::DataError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("negative value"), std::string::npos) << message;
    EXPECT_NE(message.find("(25, 22)"), std::string::npos) << message;
  }
}

TEST(MgeFit, EmptyOutskirtsTruncateAutomaticallyButNotAnExplicitRadius) {
  GaussianExpansion truth{0, 0, {{1.0, 0.3, 0.8, 0.0}}};
  ConvergenceMap map = map_of(truth, 81, 0.05);
  for (int iy = 0; iy < 81; ++iy)
    for (int ix = 0; ix < 81; ++ix)
      if (std::hypot(map.x(ix), map.y(iy)) > 1.2) map.values(iy, ix) = 0.0;
  const SectorPhotometry data = sector_photometry({map}, 0.0, 0.0);
  EXPECT_TRUE(data.truncated);
  EXPECT_LE(data.max_radius, 1.25);
  SectorSettings settings;
  settings.max_radius = 1.9;
  EXPECT_THROW(sector_photometry({map}, 0.0, 0.0, settings), core::DataError);
}

TEST(MgeFit, NonFinitePixelInAFitsMapIsADataError) {
  sublens::testing::ScratchDir dir;
  io::Image image = io::Image::Constant(16, 16, 1.0);
  image(3, 4) = std::nan("");
  {
    io::AtomicOutput output(dir.file("map.fits"));
    const char* argv[] = {"test"};
    io::FitsWriter writer(output.temp_path(), io::Provenance::for_tool("test", 1, argv));
    writer.add_image("KAPPA_STARS", image, "", 0.05, {{"ZLENS", 0.2, ""}});
    writer.close();
    output.commit();
  }
  try {
    read_convergence_map(dir.file("map.fits"), "map.fits", "KAPPA_STARS");
    FAIL() << "no error";
  } catch (const core::DataError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("map.fits[KAPPA_STARS]"), std::string::npos) << message;
    EXPECT_NE(message.find("non-finite"), std::string::npos) << message;
  }
  EXPECT_THROW(read_convergence_map(dir.file("map.fits"), "map.fits", "KAPPA_DARK"), core::DataError);
}

}  // namespace
}  // namespace sublens::mge
