// The source mesh (nearest walk, barycentric weights, neighbours), the regularisation
// matrices, the pixel-centre generators and border relocation, each against a direct
// computation written here.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include <Eigen/Dense>

#include "core/error.hpp"
#include "inversion/border.hpp"
#include "inversion/fixture.hpp"
#include "inversion/regularisation.hpp"
#include "inversion/source_mesh.hpp"
#include "support/test_support.hpp"

namespace sublens::inversion {
namespace {

using sublens::testing::IsClose;

Points random_points(int n, std::uint64_t seed, double half_width = 1.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-half_width, half_width);
  Points p;
  for (int i = 0; i < n; ++i) p.x.push_back(u(rng)), p.y.push_back(u(rng));
  return p;
}

TEST(InversionMesh, NearestWalkFindsTheBruteForceNearestCentre) {
  const Points c = random_points(300, 1);
  const SourceMesh mesh(c.x.data(), c.y.data(), c.size(), 1e-12);
  const Points q = random_points(3000, 2, 1.5);  // also outside the hull
  int hint = 0;
  for (int k = 0; k < q.size(); ++k) {
    int best = 0;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (int j = 0; j < c.size(); ++j) {
      const double d2 = std::pow(q.x[k] - c.x[j], 2) + std::pow(q.y[k] - c.y[j], 2);
      if (d2 < best_d2) best_d2 = d2, best = j;
    }
    hint = mesh.nearest(q.x[k], q.y[k], k % 2 ? hint : (k * 7) % c.size());
    ASSERT_EQ(hint, best) << "query " << k;
  }
}


// Hubs of high degree (a centre inside rings of 9 to 23 points: 1 to 3 chunks of eight
// neighbours in the vectorised walk, with padded lanes) and queries that tie exactly
// (on the perpendicular bisector of two centres: the walk must still end on a nearest one).
TEST(InversionMesh, NearestWalkOnHighDegreeVerticesAndExactTies) {
  Points c;
  for (int hub = 0; hub < 4; ++hub) {
    const double cx = 3.0 * (hub % 2), cy = 3.0 * (hub / 2);
    const int ring = 9 + 5 * hub + (hub == 3 ? -1 : 0);  // 9, 14, 19, 23
    c.x.push_back(cx);
    c.y.push_back(cy);
    for (int k = 0; k < ring; ++k) {
      const double angle = 2 * std::numbers::pi * (k + 0.3 * hub) / ring;
      c.x.push_back(cx + std::cos(angle));
      c.y.push_back(cy + std::sin(angle));
    }
  }
  const SourceMesh mesh(c.x.data(), c.y.data(), c.size(), 1e-12);
  int max_degree = 0;
  for (int v = 0; v < mesh.size(); ++v)
    max_degree = std::max(max_degree, mesh.neighbour_start()[v + 1] - mesh.neighbour_start()[v]);
  EXPECT_GE(max_degree, 17);  // some vertex needs three chunks
  Points q = random_points(4000, 5, 1.0);
  for (double& x : q.x) x = 1.5 + 2.4 * x;
  for (double& y : q.y) y = 1.5 + 2.4 * y;
  q.x.push_back(0.5), q.y.push_back(0.0);  // exactly equidistant from hub 0 (0, 0) and its ring point (1, 0)
  int hint = 0;
  for (int k = 0; k < q.size(); ++k) {
    double best_d2 = std::numeric_limits<double>::infinity();
    for (int j = 0; j < c.size(); ++j)
      best_d2 = std::min(best_d2, std::pow(q.x[k] - c.x[j], 2) + std::pow(q.y[k] - c.y[j], 2));
    for (int start : {hint, (k * 13) % c.size()}) {
      const int got = mesh.nearest(q.x[k], q.y[k], start);
      const double got_d2 = std::pow(q.x[k] - c.x[got], 2) + std::pow(q.y[k] - c.y[got], 2);
      ASSERT_LE(got_d2, best_d2 * (1 + 1e-14)) << "query " << k << " from " << start;
      hint = got;
    }
  }
}
TEST(InversionMesh, NeighboursAreSymmetricAndFormAPlanarTriangulation) {
  const Points c = random_points(200, 3);
  const SourceMesh mesh(c.x.data(), c.y.data(), c.size(), 1e-12);
  const auto& start = mesh.neighbour_start();
  const auto& nb = mesh.neighbours();
  for (int i = 0; i < mesh.size(); ++i)
    for (int k = start[i]; k < start[i + 1]; ++k) {
      const int j = nb[k];
      EXPECT_NE(i, j);
      EXPECT_TRUE(std::binary_search(nb.begin() + start[j], nb.begin() + start[j + 1], i));
    }
  // Euler: a triangulation of n points with h on the hull has 2n - 2 - h triangles and
  // 3n - 3 - h edges.
  int hull = 0;
  for (int t : mesh.triangle_neighbours()) hull += t < 0;
  EXPECT_EQ(mesh.triangle_count(), 2 * mesh.size() - 2 - hull);
  EXPECT_EQ(static_cast<int>(nb.size()) / 2, 3 * mesh.size() - 3 - hull);
}

TEST(InversionMesh, BarycentricWeightsReproduceLinearFunctionsAndAreContinuous) {
  const Points c = random_points(150, 4);
  const SourceMesh mesh(c.x.data(), c.y.data(), c.size(), 1e-12);
  auto f = [](double x, double y) { return 0.3 + 1.7 * x - 0.9 * y; };
  const Points q = random_points(2000, 5, 1.3);
  int t = 0;
  for (int k = 0; k < q.size(); ++k) {
    const Barycentric b = mesh.interpolate(q.x[k], q.y[k], t);
    double total = 0, value = 0, px = 0, py = 0;
    for (int e = 0; e < 3; ++e) {
      if (b.vertex[e] < 0) continue;
      EXPECT_GE(b.weight[e], 0.0);
      total += b.weight[e];
      value += b.weight[e] * f(c.x[b.vertex[e]], c.y[b.vertex[e]]);
      px += b.weight[e] * c.x[b.vertex[e]];
      py += b.weight[e] * c.y[b.vertex[e]];
    }
    ASSERT_TRUE(IsClose(total, 1.0, 1e-12));
    // Inside the hull the weighted vertices reproduce the point (and any linear function);
    // outside, they give the point's nearest hull point, which is no farther than any centre.
    if (std::hypot(px - q.x[k], py - q.y[k]) < 1e-9) {
      EXPECT_TRUE(IsClose(value, f(q.x[k], q.y[k]), 1e-9, 1e-12));
    } else {
      const int nearest = mesh.nearest(q.x[k], q.y[k], 0);
      EXPECT_LE(std::hypot(px - q.x[k], py - q.y[k]),
                std::hypot(c.x[nearest] - q.x[k], c.y[nearest] - q.y[k]) + 1e-12);
    }
  }
  // Continuity along a line that crosses many triangles and leaves the hull.
  double previous = 0;
  for (int k = 0; k <= 4000; ++k) {
    const double x = -1.4 + 2.8 * k / 4000.0, y = 0.37 * x + 0.05;
    const Barycentric b = mesh.interpolate(x, y, t);
    double value = 0;
    for (int e = 0; e < 3; ++e)
      if (b.vertex[e] >= 0) value += b.weight[e] * std::sin(3 * c.x[b.vertex[e]]) * c.y[b.vertex[e]];
    if (k) {
      EXPECT_LT(std::abs(value - previous), 0.01) << "jump at x = " << x;
    }
    previous = value;
  }
}

TEST(InversionMesh, RejectsDegenerateCentres) {
  const double x[] = {0, 1, 0, 1}, y[] = {0, 0, 1, 0};
  EXPECT_THROW(SourceMesh(x, y, 4, 1e-10), core::NumericalError);  // a duplicate
  EXPECT_THROW(SourceMesh(x, y, 2, 1e-10), core::NumericalError);  // too few
  const double nan_x[] = {0, 1, std::nan("")};
  EXPECT_THROW(SourceMesh(nan_x, y, 3, 1e-10), core::NumericalError);
}

// ---- regularisation ----

struct MeshCase {
  Points centres;
  SparseRows mapping;
  std::vector<double> adapt;
};

MeshCase mesh_case() {
  MeshCase m;
  m.centres = random_points(80, 6);
  // A mapping of 200 "pixels": each pixel's light split between two random cells.
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> cell(0, 79);
  std::uniform_real_distribution<double> u(0, 1);
  m.mapping.start.push_back(0);
  for (int i = 0; i < 200; ++i) {
    const double a = u(rng);
    m.mapping.index.push_back(cell(rng)), m.mapping.value.push_back(a);
    m.mapping.index.push_back(cell(rng)), m.mapping.value.push_back(1 - a);
    m.mapping.start.push_back(static_cast<int>(m.mapping.index.size()));
    m.adapt.push_back(std::exp(-3 * u(rng)));
  }
  return m;
}

Eigen::MatrixXd dense(const LowerMatrix& h) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(h.size, h.size);
  for (int c = 0; c < h.size; ++c)
    for (int k = h.column_start[c]; k < h.column_start[c + 1]; ++k) {
      m(h.row[k], c) = h.value[k];
      m(c, h.row[k]) = h.value[k];
    }
  return m;
}

TEST(InversionRegularisation, BothMatricesAreSymmetricPsdWithTheStatedQuadraticForm) {
  const MeshCase m = mesh_case();
  const SourceMesh mesh(m.centres.x.data(), m.centres.y.data(), m.centres.size(), 1e-12);
  const auto& start = mesh.neighbour_start();
  const auto& nb = mesh.neighbours();
  const double eps = 1e-8;
  // Cell signals computed here: mean adapt value over the light each cell received.
  std::vector<double> num(80, 0), den(80, 0);
  for (int i = 0; i < 200; ++i)
    for (int k = m.mapping.start[i]; k < m.mapping.start[i + 1]; ++k)
      num[m.mapping.index[k]] += m.mapping.value[k] * m.adapt[i], den[m.mapping.index[k]] += m.mapping.value[k];
  std::vector<double> signal(80);
  for (int j = 0; j < 80; ++j) signal[j] = den[j] > 0 ? num[j] / den[j] : 0;
  const double max_signal = *std::max_element(signal.begin(), signal.end());
  const std::vector<double> lib_signal = pixel_signals(m.mapping, 80, m.adapt);
  for (int j = 0; j < 80; ++j) EXPECT_TRUE(IsClose(lib_signal[j], signal[j] / max_signal, 1e-12));

  std::mt19937_64 rng(8);
  std::normal_distribution<double> normal;
  std::vector<double> s(80);
  for (double& v : s) v = normal(rng);

  for (int kind = 0; kind < 3; ++kind) {
    Regularisation reg = kind == 0 ? Regularisation::constant(1.3)
                                   : Regularisation::adaptive(2.0, 0.4, 0.7, m.adapt);
    reg.paper_double_square = kind == 2;
    const LowerMatrix h =
        regularisation_matrix(mesh, regularisation_edge_weights(reg, mesh, m.mapping), eps);
    const Eigen::MatrixXd hd = dense(h);
    // The stated quadratic forms, summed directly.
    double expected = 0;
    for (int i = 0; i < 80; ++i) {
      expected += eps * s[i] * s[i];
      for (int k = start[i]; k < start[i + 1]; ++k) {
        const int j = nb[k];
        const double d2 = (s[i] - s[j]) * (s[i] - s[j]);
        if (kind == 0) {
          if (j > i) expected += 1.3 * 1.3 * d2;  // unordered pairs
        } else {
          const double sj = std::pow(signal[j] / max_signal, 0.7);
          double wj = std::pow(2.0 * sj + 0.4 * (1 - sj), 2);
          if (kind == 2) wj *= wj;
          expected += wj * d2;  // every i and every neighbour j
        }
      }
    }
    SCOPED_TRACE(kind);
    EXPECT_TRUE(IsClose(quadratic_form(h, s), expected, 1e-12));
    const Eigen::Map<const Eigen::VectorXd> sv(s.data(), 80);
    EXPECT_TRUE(IsClose(sv.dot(hd * sv), expected, 1e-12));
    EXPECT_TRUE(hd.isApprox(hd.transpose(), 0.0));
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(hd);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);  // eps > 0 makes it definite
    EXPECT_TRUE(IsClose(eig.eigenvalues().minCoeff(), eps, 1e-3));  // the constant vector
  }
}

// ---- pixel centres ----

TEST(InversionPixelisation, MagnificationGridKeepsTheGridPointsInsideTheMask) {
  testing::SmallProblemSpec spec;
  const InversionProblem p(testing::empty_image(spec), spec.settings);
  const Points g = magnification_grid(p, 20, 20);
  // Box = extent of the mask pixels + one pixel, cut in 20 steps; count points in the disc.
  const double extent = (*std::max_element(p.pixel_x().begin(), p.pixel_x().end()) -
                         *std::min_element(p.pixel_x().begin(), p.pixel_x().end())) + spec.scale;
  const double step = extent / 20;
  int inside = 0;
  for (int j = 0; j < 20; ++j)
    for (int i = 0; i < 20; ++i) {
      const double x = (i - 9.5) * step, y = (j - 9.5) * step;
      // The grid point's pixel centre must be inside the mask radius.
      const double px = std::round(x / spec.scale + 0.5 * (spec.side - 1)) - 0.5 * (spec.side - 1);
      const double py = std::round(y / spec.scale + 0.5 * (spec.side - 1)) - 0.5 * (spec.side - 1);
      inside += std::hypot(px, py) * spec.scale <= spec.mask_radius;
    }
  EXPECT_EQ(g.size(), inside);
  EXPECT_GT(g.size(), 250);
  for (int k = 0; k < g.size(); ++k) EXPECT_LT(std::hypot(g.x[k], g.y[k]), spec.mask_radius + spec.scale);
}

TEST(InversionPixelisation, BrightnessWeightsAndKMeansAreSeededAndFollowTheLight) {
  testing::SmallProblemSpec spec;
  const testing::Lens lens;
  const InversionProblem p(testing::empty_image(spec), spec.settings);
  const std::vector<double> adapt = adapt_image_with_floor(testing::lensed_image(spec, lens));
  BrightnessSettings settings;
  settings.pixels = 60;
  settings.weight_floor = 0.1;
  settings.weight_power = 2.0;
  const std::vector<double> w = brightness_weights(adapt, settings);
  const auto [lo, hi] = std::minmax_element(adapt.begin(), adapt.end());
  for (std::size_t i = 0; i < adapt.size(); i += 13)
    EXPECT_TRUE(IsClose(w[i], std::pow((adapt[i] - *lo) / (*hi - *lo) + 0.1, 2.0), 1e-12));
  settings.floor_times_max = true;
  EXPECT_TRUE(IsClose(brightness_weights(adapt, settings)[5],
                      std::pow((adapt[5] - *lo) / (*hi - *lo) + 0.1 * *hi, 2.0), 1e-12));
  settings.floor_times_max = false;

  const Points a = brightness_centres(p, adapt, settings);
  const Points b = brightness_centres(p, adapt, settings);
  settings.seed = 99;
  const Points c = brightness_centres(p, adapt, settings);
  ASSERT_EQ(a.size(), 60);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_NE(a.x, c.x);
  // Weighted KMeans puts more centres where the light is: the mean weight at the centres'
  // pixels is above the mean weight of all pixels.
  double at_centres = 0, overall = 0;
  for (double v : w) overall += v / w.size();
  for (int k = 0; k < a.size(); ++k) {
    int best = 0;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (int i = 0; i < p.pixel_count(); ++i) {
      const double d2 = std::pow(p.pixel_x()[i] - a.x[k], 2) + std::pow(p.pixel_y()[i] - a.y[k], 2);
      if (d2 < best_d2) best_d2 = d2, best = i;
    }
    at_centres += w[best] / a.size();
  }
  EXPECT_GT(at_centres, 1.5 * overall);
  settings.pixels = 2;
  EXPECT_THROW(brightness_centres(p, adapt, settings), core::InputError);
}

// ---- border relocation ----

TEST(InversionBorder, MovesOnlyPointsBeyondTheBorderOntoItsRadius) {
  testing::SmallProblemSpec spec;
  spec.settings.sub_grid = 2;
  const InversionProblem p(testing::empty_image(spec), spec.settings);
  // A "lens" that shrinks the plane by 2: the traced border is the circle of radius ~0.8.
  std::vector<double> tx(p.sub_pixel_x()), ty(p.sub_pixel_y());
  for (double& v : tx) v *= 0.5;
  for (double& v : ty) v *= 0.5;
  const BorderRelocator border(p, tx.data(), ty.data());
  double rmin = 1e9, rmax = 0;
  for (std::size_t k = 0; k < border.border_x().size(); ++k) {
    const double r = std::hypot(border.border_x()[k] - border.origin_x(),
                                border.border_y()[k] - border.origin_y());
    rmin = std::min(rmin, r), rmax = std::max(rmax, r);
  }
  EXPECT_GT(rmin, 0.5 * (spec.mask_radius - 2 * spec.scale));
  std::vector<double> x = {0.1, 0.3, 3.0, -2.0, 0.0}, y = {0.0, -0.2, 0.0, 2.0, -10.0};
  const std::vector<double> x0 = x, y0 = y;
  border.relocate(x.data(), y.data(), 5);
  for (int k = 0; k < 2; ++k) {  // inside: untouched
    EXPECT_EQ(x[k], x0[k]);
    EXPECT_EQ(y[k], y0[k]);
  }
  for (int k = 2; k < 5; ++k) {
    const double r = std::hypot(x[k] - border.origin_x(), y[k] - border.origin_y());
    EXPECT_GE(r, rmin - 1e-12);
    EXPECT_LE(r, rmax + 1e-12);
    // Moved radially: the direction from the origin is kept.
    const double before = std::atan2(y0[k] - border.origin_y(), x0[k] - border.origin_x());
    const double after = std::atan2(y[k] - border.origin_y(), x[k] - border.origin_x());
    EXPECT_NEAR(before, after, 1e-12);
  }
}

TEST(InversionBorder, IsANoOpForAnIdentityLens) {
  testing::SmallProblemSpec spec;
  spec.settings.sub_grid = 2;
  const InversionProblem p(testing::empty_image(spec), spec.settings);
  std::vector<double> x(p.sub_pixel_x()), y(p.sub_pixel_y());
  const BorderRelocator border(p, x.data(), y.data());
  border.relocate(x.data(), y.data(), static_cast<int>(x.size()));
  int moved = 0;
  double largest_shift = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double shift = std::hypot(x[k] - p.sub_pixel_x()[k], y[k] - p.sub_pixel_y()[k]);
    moved += shift > 1e-12;
    largest_shift = sublens::testing::worst_of(largest_shift, shift);
  }
  // Only corner sub-pixels of edge pixels that stick out beyond the outermost border
  // sub-pixels may move, and only slightly: by less than a sub-pixel (0.05" here).
  EXPECT_LT(moved, static_cast<int>(p.edge_pixels().size()) * 4);
  EXPECT_LT(largest_shift, spec.scale / spec.settings.sub_grid);
}

}  // namespace
}  // namespace sublens::inversion
