#include "lensing/image_positions.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include <limits>

namespace sublens::lensing {
namespace {

struct Traced {
  double beta_x = 0, beta_y = 0;
  double a11 = 1, a12 = 0, a21 = 0, a22 = 1;  // A = d beta / d theta
  bool finite = false;
};

// beta and A at (x, y) from alpha at the point and its four central-difference neighbours.
Traced trace_with_jacobian(const DeflectionFunction& deflections, double x, double y, double h) {
  const std::array<double, 5> px{x, x + h, x - h, x, x};
  const std::array<double, 5> py{y, y, y, y + h, y - h};
  std::array<double, 5> ax{}, ay{};
  deflections(px.data(), py.data(), px.size(), ax.data(), ay.data());
  Traced t;
  t.beta_x = x - ax[0];
  t.beta_y = y - ay[0];
  t.a11 = 1 - (ax[1] - ax[2]) / (2 * h);
  t.a12 = -(ax[3] - ax[4]) / (2 * h);
  t.a21 = -(ay[1] - ay[2]) / (2 * h);
  t.a22 = 1 - (ay[3] - ay[4]) / (2 * h);
  t.finite = std::isfinite(t.beta_x) && std::isfinite(t.beta_y) && std::isfinite(t.a11) && std::isfinite(t.a12) &&
             std::isfinite(t.a21) && std::isfinite(t.a22);
  return t;
}

// Newton's method on beta(theta) = beta0 from a triangle's estimate; false when it does not
// converge inside the region (a candidate near a critical curve may run off).
bool solve_from(const DeflectionFunction& deflections, double source_x, double source_y,
                const ImagePositionSettings& s, double x, double y, ImagePosition& out) {
  const double max_step = 2 * s.spacing;
  for (int step = 0; step <= s.max_newton_steps; ++step) {
    const Traced t = trace_with_jacobian(deflections, x, y, s.difference_step);
    if (!t.finite) return false;
    const double rx = source_x - t.beta_x, ry = source_y - t.beta_y;
    const double residual = std::hypot(rx, ry);
    const double det = t.a11 * t.a22 - t.a12 * t.a21;
    if (residual < s.tolerance) {
      out = {x, y, det != 0 ? 1.0 / det : std::numeric_limits<double>::infinity(), residual};
      return true;
    }
    if (det == 0 || !std::isfinite(det)) return false;
    double dx = (t.a22 * rx - t.a12 * ry) / det;
    double dy = (-t.a21 * rx + t.a11 * ry) / det;
    const double length = std::hypot(dx, dy);
    if (length > max_step) {
      dx *= max_step / length;
      dy *= max_step / length;
    }
    x += dx;
    y += dy;
    if (std::abs(x - s.centre_x) > s.half_extent + s.spacing || std::abs(y - s.centre_y) > s.half_extent + s.spacing) {
      return false;
    }
  }
  return false;
}

}  // namespace

std::vector<ImagePosition> image_positions(const DeflectionFunction& deflections, double source_x,
                                           double source_y, const ImagePositionSettings& s) {
  if (!(s.spacing > 0) || !(s.half_extent > 0) || !(s.tolerance > 0) || !(s.difference_step > 0)) {
    throw core::InputError(core::Location{"image positions", "settings"},
                           "the spacing, half extent, tolerance and difference step must be positive");
  }
  const long per_side = std::lround(2 * s.half_extent / s.spacing) + 1;
  if (per_side < 2 || per_side * per_side > 4000000) {
    throw core::InputError(core::Location{"image positions", "spacing"}, "the triangle grid is too small or too large",
                           std::to_string(per_side) + " nodes per side", "2 to 2000");
  }
  const std::size_t n = static_cast<std::size_t>(per_side);
  const double step = 2 * s.half_extent / static_cast<double>(n - 1);
  std::vector<double> x(n * n), y(n * n), bx(n * n), by(n * n);
  for (std::size_t j = 0; j < n; ++j) {
    for (std::size_t i = 0; i < n; ++i) {
      x[j * n + i] = s.centre_x - s.half_extent + step * static_cast<double>(i);
      y[j * n + i] = s.centre_y - s.half_extent + step * static_cast<double>(j);
    }
  }
  deflections(x.data(), y.data(), x.size(), bx.data(), by.data());
  for (std::size_t k = 0; k < x.size(); ++k) {
    bx[k] = x[k] - bx[k];
    by[k] = y[k] - by[k];
  }

  std::vector<ImagePosition> found;
  auto consider = [&](std::size_t a, std::size_t b, std::size_t c) {
    if (!std::isfinite(bx[a] + by[a] + bx[b] + by[b] + bx[c] + by[c])) return;
    // Barycentric coordinates of beta0 in the traced triangle.
    const double e1x = bx[b] - bx[a], e1y = by[b] - by[a], e2x = bx[c] - bx[a], e2y = by[c] - by[a];
    const double det = e1x * e2y - e1y * e2x;
    if (det == 0) return;
    const double px = source_x - bx[a], py = source_y - by[a];
    const double lb = (px * e2y - py * e2x) / det, lc = (e1x * py - e1y * px) / det, la = 1 - lb - lc;
    constexpr double kEdge = -1e-9;
    if (la < kEdge || lb < kEdge || lc < kEdge) return;
    ImagePosition solution;
    if (!solve_from(deflections, source_x, source_y, s, la * x[a] + lb * x[b] + lc * x[c],
                    la * y[a] + lb * y[b] + lc * y[c], solution)) {
      return;
    }
    for (ImagePosition& known : found) {
      if (std::hypot(known.x - solution.x, known.y - solution.y) < s.merge_distance) {
        if (solution.source_residual < known.source_residual) known = solution;
        return;
      }
    }
    found.push_back(solution);
  };
  for (std::size_t j = 0; j + 1 < n; ++j) {
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const std::size_t a = j * n + i, b = a + 1, c = a + n + 1, d = a + n;
      consider(a, b, c);
      consider(a, c, d);
    }
  }
  std::vector<ImagePosition> kept;
  for (const ImagePosition& p : found) {
    if (std::abs(p.magnification) >= s.min_abs_magnification) kept.push_back(p);
  }
  std::sort(kept.begin(), kept.end(), [](const ImagePosition& a, const ImagePosition& b) {
    return std::abs(a.magnification) > std::abs(b.magnification);
  });
  return kept;
}

}  // namespace sublens::lensing
