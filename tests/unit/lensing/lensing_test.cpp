#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "lensing/einstein_radius.hpp"
#include "lensing/grid.hpp"
#include "lensing/lens_model.hpp"
#include "lensing/point_list.hpp"
#include "lensing/test_profiles.hpp"
#include "lensing/tracer.hpp"
#include "profiles/nfw.hpp"
#include "profiles/gaussian_oracle.hpp"
#include "support/test_support.hpp"

namespace sublens::lensing {
namespace {

using testing::IsClose;

TEST(LensingGrid, SubPixelsAreTheCellMidpoints) {
  const ImageShape shape{3, 4, 0.1};
  const ImageGrid grid = ImageGrid::uniform(shape, 4);
  ASSERT_EQ(grid.pixel_count(), 12u);
  ASSERT_EQ(grid.ray_count(), 12u * 16u);
  // Pixel (ix=0, iy=0): centre (-0.15, -0.1); first sub-pixel at centre - 3/8 h in x and y.
  EXPECT_NEAR(grid.x()[0], -0.15 - 0.0375, 1e-15);
  EXPECT_NEAR(grid.y()[0], -0.1 - 0.0375, 1e-15);
  EXPECT_NEAR(grid.x()[1], -0.15 - 0.0125, 1e-15);  // x fastest within the pixel
  EXPECT_NEAR(grid.y()[4], -0.1 - 0.0125, 1e-15);
  // Every sub-pixel lies inside its pixel, and distinct sub-pixels never coincide.
  for (std::size_t p = 0; p < grid.pixel_count(); ++p) {
    const int index = grid.pixel_indices()[p];
    const double xc = io::pixel_offset(index % 4, 4, 0.1), yc = io::pixel_offset(index / 4, 3, 0.1);
    for (int k = 0; k < 16; ++k) {
      EXPECT_LT(std::abs(grid.x()[p * 16 + k] - xc), 0.05);
      EXPECT_LT(std::abs(grid.y()[p * 16 + k] - yc), 0.05);
    }
  }
}

TEST(LensingGrid, BinningIsExactForLinearFunctionsAndMidpointForQuadratics) {
  const double h = 0.05;
  for (const int sub : {1, 2, 4, 5}) {
    const ImageShape shape{5, 6, h};
    const ImageGrid grid = ImageGrid::uniform(shape, sub);
    std::vector<double> linear(grid.ray_count()), square(grid.ray_count());
    for (std::size_t i = 0; i < grid.ray_count(); ++i) {
      linear[i] = 0.7 - 1.3 * grid.x()[i] + 2.9 * grid.y()[i];
      square[i] = grid.x()[i] * grid.x()[i];
    }
    const auto binned = grid.bin(linear);
    const auto binned_square = grid.bin(square);
    for (std::size_t p = 0; p < grid.pixel_count(); ++p) {
      const int index = grid.pixel_indices()[p];
      const double xc = io::pixel_offset(index % 6, 6, h), yc = io::pixel_offset(index / 6, 5, h);
      // The exact pixel average of a linear function is its value at the centre.
      EXPECT_TRUE(IsClose(binned[p], 0.7 - 1.3 * xc + 2.9 * yc, 1e-14, 1e-15));
      // Midpoint rule on s cells: mean of x^2 = xc^2 + h^2/12 (1 - 1/s^2), the exact
      // average being xc^2 + h^2/12.
      EXPECT_TRUE(IsClose(binned_square[p], xc * xc + h * h / 12 * (1 - 1.0 / (sub * sub)), 1e-12, 1e-16));
    }
  }
}

TEST(LensingGrid, MaskedGridKeepsMaskOrderAndImageRoundTrip) {
  imaging::Mask mask = imaging::Mask::Constant(4, 5, false);
  mask(1, 2) = mask(3, 0) = mask(0, 4) = true;
  const ImageShape shape{4, 5, 0.2};
  const ImageGrid grid = ImageGrid::masked(shape, mask, 2);
  ASSERT_EQ(grid.pixel_indices(), (std::vector<int>{4, 7, 15}));
  io::Image image = io::Image::Zero(4, 5);
  image(1, 2) = 3;
  image(3, 0) = 5;
  image(0, 4) = 7;
  const auto values = grid.from_image(image);
  EXPECT_EQ(values, (std::vector<double>{7, 3, 5}));
  const io::Image back = grid.to_image(values, -1.0);
  EXPECT_EQ(back(1, 2), 3);
  EXPECT_EQ(back(0, 0), -1.0);
  EXPECT_NEAR(grid.x()[0], io::pixel_offset(4, 5, 0.2) - 0.05, 1e-15);
}

LensModel sis_model(double b, double cx = 0, double cy = 0) {
  return LensModel::from_profiles({}, {std::make_shared<testing::TestSis>(b, cx, cy)},
                                  {std::make_shared<testing::TestGaussianLight>(2.0, 0.1, 0.05, -0.02)});
}

TEST(LensingTracer, TracesThroughTheSumOfAllMassProfiles) {
  const LensModel model = LensModel::from_profiles(
      {}, {std::make_shared<testing::TestSis>(1.0, 0.1, 0.0), std::make_shared<testing::TestSis>(0.2, 0.8, 0.1)},
      {std::make_shared<testing::TestGaussianLight>(1.5, 0.2)});
  const auto shared = std::make_shared<const ImageGrid>(ImageGrid::uniform({20, 21, 0.1}, 2));
  const ImageGrid& grid = *shared;
  Tracer tracer(model, shared);
  for (std::size_t i = 0; i < grid.ray_count(); i += 37) {
    const double x = grid.x()[i], y = grid.y()[i];
    const double r1 = std::hypot(x - 0.1, y), r2 = std::hypot(x - 0.8, y - 0.1);
    const double ax = (x - 0.1) / r1 + 0.2 * (x - 0.8) / r2, ay = y / r1 + 0.2 * (y - 0.1) / r2;
    EXPECT_TRUE(IsClose(tracer.deflection_x()[i], ax, 1e-14, 1e-15));
    EXPECT_TRUE(IsClose(tracer.source_y()[i], y - ay, 1e-14, 1e-15));
  }
  // Image = sub-pixel mean of I(beta); check one pixel by hand.
  const auto image = tracer.image();
  double sum = 0;
  for (int k = 0; k < 4; ++k) {
    const double bx = tracer.source_x()[100 * 4 + k], by = tracer.source_y()[100 * 4 + k];
    sum += 1.5 * std::exp(-(bx * bx + by * by) / (2 * 0.04));
  }
  EXPECT_TRUE(IsClose(image[100], sum / 4, 1e-14));
  // Another source reuses the same deflections.
  const auto other = tracer.image({std::make_shared<testing::TestLinearLight>(1.0, 2.0, 0.0)});
  double expected = 0;
  for (int k = 0; k < 4; ++k) expected += 1.0 + 2.0 * tracer.source_x()[100 * 4 + k];
  EXPECT_TRUE(IsClose(other[100], expected / 4, 1e-14));
  // Retracing another model into the same buffers equals a fresh trace of it.
  const LensModel single = LensModel::from_profiles({}, {std::make_shared<testing::TestSis>(0.7)},
                                                    {std::make_shared<testing::TestGaussianLight>(1.0, 0.3)});
  tracer.retrace(single);
  const Tracer fresh(single, shared);
  EXPECT_EQ(tracer.source_x(), fresh.source_x());
  std::vector<double> into(grid.pixel_count());
  tracer.image_into(into.data());
  EXPECT_EQ(into, fresh.image());
}

TEST(LensingTracer, TwoThreadsGiveBitwiseTheSameDeflections) {
  const LensModel model = sis_model(1.1, 0.03, -0.02);
  const ImageGrid grid = ImageGrid::uniform({30, 31, 0.05}, 2);
  RayTracingSettings one, two;
  two.threads = 2;
  two.min_rays_per_thread = 100;  // force the split on this small grid
  const Tracer a(model, ImageGrid(grid), one), b(model, ImageGrid(grid), two);
  EXPECT_EQ(a.deflection_x(), b.deflection_x());
  EXPECT_EQ(a.deflection_y(), b.deflection_y());
}

TEST(LensingEinsteinRadius, RecoversSisRadiiAndSums) {
  // SIS: mean kappa inside r is b / r.
  const LensModel sis = sis_model(1.2, 0.3, -0.1);
  EXPECT_TRUE(IsClose(mean_convergence_within(sis, 0.6, 0.3, -0.1), 2.0, 1e-12));
  const auto theta = einstein_radius(sis, 0.3, -0.1);
  ASSERT_TRUE(theta.has_value());
  EXPECT_TRUE(IsClose(*theta, 1.2, 1e-8));
  // Two SIS at one centre add: b = 0.5 + 0.35.
  const LensModel pair = LensModel::from_profiles(
      {}, {std::make_shared<testing::TestSis>(0.5), std::make_shared<testing::TestSis>(0.35)}, {});
  EXPECT_TRUE(IsClose(*einstein_radius(pair, 0, 0), 0.85, 1e-8));
  // A model that is sub-critical everywhere has none.
  const LensModel empty = LensModel::from_profiles({}, {}, {});
  EXPECT_FALSE(einstein_radius(empty, 0, 0).has_value());
}

TEST(LensingModel, RejectsWrongSchemaMissingKeysAndUnknownTypes) {
  auto parse = [](const std::string& text) {
    const io::JsonDocument document = io::parse_json(text, "m.json");
    return LensModel::from_json(io::JsonNode(document));
  };
  auto message = [&](const std::string& text) -> std::string {
    try {
      parse(text);
    } catch (const core::DataError& error) {
      return error.what();
    }
    return "no error";
  };
  EXPECT_NE(message(R"({"schema": "sublens/result", "version": 1})").find("m.json[schema]: wrong schema"),
            std::string::npos);
  EXPECT_NE(message(R"({"schema": "sublens/model", "version": 1, "mass": []})").find("m.json[redshifts]: missing key"),
            std::string::npos);
  EXPECT_NE(message(R"({"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.5, "source": 0.2},
                        "mass": []})").find("m.json[redshifts.source]"),
            std::string::npos);
  EXPECT_NE(message(R"({"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.2, "source": 2.5},
                        "mass": [{"type": "no_such_profile"}]})").find("m.json[mass[0].type]: unknown profile type"),
            std::string::npos);
  EXPECT_NE(message(R"({"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.2, "source": 2.5},
                        "mass": [], "extra": 1})").find("m.json[extra]: unknown key"),
            std::string::npos);
  EXPECT_NE(message(R"({"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.2, "source": 2.5},
                        "cosmology": "wmap9", "mass": []})")
                .find("m.json[cosmology]: unknown cosmology; got 'wmap9'; expected 'planck15' or"),
            std::string::npos);
  // An empty mass list is a valid (unlensed) model; its context carries the redshifts.
  const LensModel empty = parse(R"({"schema": "sublens/model", "version": 1,
                                    "redshifts": {"lens": 0.3, "source": 1.5}, "mass": []})");
  EXPECT_EQ(empty.context().z_lens, 0.3);
  EXPECT_EQ(empty.context().cosmology, "planck15");
  EXPECT_EQ(empty.to_json()["redshifts"]["source"], 1.5);
}

TEST(LensingModel, ScalingASourceWithoutSpecsMultipliesItsLight) {
  const LensModel model = sis_model(1.0);
  const LensModel brighter = model.with_source_scaled(2.5);
  const double x[2] = {0.0, 0.1}, y[2] = {0.0, -0.05};
  double a[2], b[2];
  model.source_intensity(x, y, 2, a);
  brighter.source_intensity(x, y, 2, b);
  EXPECT_TRUE(IsClose(b[0], 2.5 * a[0], 1e-15));
  EXPECT_TRUE(IsClose(b[1], 2.5 * a[1], 1e-15));
}

TEST(LensingPoints, ReadsPairsAndNamesTheBadLine) {
  std::istringstream good("# header\n0.1 0.2\n\n  -1e-3\t5\n");
  const PointList points = read_points(good, "p.txt");
  EXPECT_EQ(points.x, (std::vector<double>{0.1, -1e-3}));
  EXPECT_EQ(points.y, (std::vector<double>{0.2, 5}));
  for (const char* bad : {"0.1 0.2\n0.3\n", "0.1 0.2\n1 2 3\n", "0.1 0.2\nx 2\n", "0.1 0.2\nnan 1\n"}) {
    std::istringstream in(bad);
    try {
      read_points(in, "p.txt");
      ADD_FAILURE() << "no error for " << bad;
    } catch (const core::InputError& error) {
      EXPECT_NE(std::string(error.what()).find("p.txt[line 2]"), std::string::npos) << error.what();
    }
  }
}

}  // namespace
}  // namespace sublens::lensing

namespace sublens::lensing {
namespace {

// The reference galaxy's projections as an "mge" model. The reference writes each Gaussian
// as kappa0 exp(-(x'^2 + y'^2/q^2) / (2 sigma_major^2)); the registry's Gaussian uses the
// circularised radius, exp(-(q x'^2 + y'^2/q) / (2 sigma^2)), so sigma = sqrt(q) sigma_major.
LensModel reference_galaxy(const std::string& projection) {
  const io::JsonDocument reference = io::read_json(testing::shared_reference("galaxy-model.json"));
  const io::Json& components = reference.root["projected_components"][projection];
  io::Json gaussians = io::Json::array();
  for (const auto& c : components) {
    const double q = c["axis_ratio"].get<double>();
    gaussians.push_back({{"kappa0", c["kappa0"]}, {"sigma", std::sqrt(q) * c["sigma_major_arcsec"].get<double>()},
                         {"q", q}, {"phi", c["pa_deg"]}});
  }
  io::Json model = io::make_document(kModelSchema, kModelVersion);
  model["redshifts"] = {{"lens", 0.2}, {"source", 2.5}};
  model["mass"] = io::Json::array({{{"type", "mge"}, {"centre", {0.0, 0.0}}, {"gaussians", gaussians}}});
  return LensModel::from_json(io::JsonNode(model, "reference galaxy"));
}

TEST(LensingEinsteinRadius, MatchesTheReferenceGalaxyQuadrature) {
  const io::JsonDocument reference = io::read_json(testing::shared_reference("galaxy-model.json"));
  for (const char* projection : {"proj1_pointy", "proj2_round"}) {
    const LensModel model = reference_galaxy(projection);
    const double expected = reference.root["measurements"][projection]["theta_E_arcsec"].get<double>();
    const auto theta = einstein_radius(model, 0, 0);
    ASSERT_TRUE(theta.has_value());
    // The reference rounds to 1e-6 arcsec.
    EXPECT_TRUE(IsClose(*theta, expected, 0, 2e-6)) << projection;
  }
}

TEST(LensingModel, CombinesPartsAndRefusesMismatchedRedshifts) {
  auto parse = [](const std::string& text, const std::string& label) {
    const io::JsonDocument document = io::parse_json(text, label);
    return LensModel::from_json(io::JsonNode(document));
  };
  const LensModel a = parse(R"({"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.2, "source": 2.5},
      "mass": [{"type": "sie", "einstein_radius": 0.5}]})", "a.json");
  const LensModel b = parse(R"({"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.2, "source": 2.5},
      "mass": [{"type": "sie", "einstein_radius": 0.3, "centre": [0.1, 0.0]}]})", "b.json");
  const LensModel c = parse(R"({"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.3, "source": 2.5},
      "mass": []})", "c.json");
  const LensModel both = LensModel::combine({a, b}, {"a.json", "b.json"});
  ASSERT_EQ(both.mass().size(), 2u);
  const double x = 0.7, y = 0.2;
  double ax[3], ay[3];
  a.deflections(&x, &y, 1, &ax[0], &ay[0]);
  b.deflections(&x, &y, 1, &ax[1], &ay[1]);
  both.deflections(&x, &y, 1, &ax[2], &ay[2]);
  EXPECT_TRUE(IsClose(ax[2], ax[0] + ax[1], 1e-15));
  EXPECT_TRUE(IsClose(ay[2], ay[0] + ay[1], 1e-15));
  try {
    LensModel::combine({a, c}, {"a.json", "c.json"});
    ADD_FAILURE();
  } catch (const core::DataError& error) {
    EXPECT_NE(std::string(error.what()).find("c.json[redshifts]"), std::string::npos) << error.what();
  }
  // Round trip through to_json.
  const io::Json json = both.to_json();
  const LensModel again = LensModel::from_json(io::JsonNode(json, "again"));
  double ax2, ay2;
  again.deflections(&x, &y, 1, &ax2, &ay2);
  EXPECT_EQ(ax2, ax[2]);
}

}  // namespace
}  // namespace sublens::lensing

namespace sublens::lensing {
namespace {

// with_deflection_window: the profiles rebuilt for rays within the window, so the elliptical
// NFW is its exact series there (as in the imaging likelihood), where without a window it is
// the paper's 30 Gaussians (errors ~1e-3). simulate uses it, so data and fits share profiles.
TEST(LensModel, DeflectionWindowMakesTheEllipticalNfwExactInsideIt) {
  const std::string text = R"({"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.2, "source": 2.5},
      "mass": [{"type": "nfw", "centre": [0.01, 0.02], "q": 0.85, "phi": 50.0, "kappa_s": 0.06, "scale_radius": 20.0}]})";
  const io::JsonDocument document = io::parse_json(text, "nfw.json");
  const LensModel plain = LensModel::from_json(io::JsonNode(document));
  const LensModel windowed = plain.with_deflection_window(4.0);
  const profiles::NfwRadial radial(0.06, 20.0);
  auto kappa_xi = [&](double xi) { return radial.value(xi); };
  double worst_plain = 0, worst_windowed = 0;
  for (int i = 0; i < 24; ++i) {
    const double r = 0.05 * std::pow(3.5 / 0.05, i / 23.0), angle = 2.39996 * i;
    const double x = 0.01 + r * std::cos(angle), y = 0.02 + r * std::sin(angle);
    const auto [ox, oy] = testing::keeton_deflection(kappa_xi, 0.01, 0.02, 0.85, 50.0, x, y, 1e-12);
    double ax = 0, ay = 0;
    plain.deflections(&x, &y, 1, &ax, &ay);
    worst_plain = testing::worst_of(worst_plain, std::hypot(ax - ox, ay - oy) / std::hypot(ox, oy));
    windowed.deflections(&x, &y, 1, &ax, &ay);
    worst_windowed = testing::worst_of(worst_windowed, std::hypot(ax - ox, ay - oy) / std::hypot(ox, oy));
  }
  EXPECT_LT(worst_windowed, 1e-9);
  EXPECT_GT(worst_plain, 1e-5);  // the decomposition: what simulate used before
  EXPECT_EQ(windowed.to_json(), plain.to_json());
}

}  // namespace
}  // namespace sublens::lensing
