#include "inversion/border.hpp"

#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace sublens::inversion {

std::vector<int> border_sub_pixels(const InversionProblem& problem) {
  const int per_pixel = problem.sub_pixels_per_pixel();
  const auto& sx = problem.sub_pixel_x();
  const auto& sy = problem.sub_pixel_y();
  const double cx = problem.mask_centre_x(), cy = problem.mask_centre_y();
  std::vector<int> out;
  out.reserve(problem.edge_pixels().size());
  for (int pixel : problem.edge_pixels()) {
    int best = pixel * per_pixel;
    double best_r2 = -1;
    for (int k = pixel * per_pixel; k < (pixel + 1) * per_pixel; ++k) {
      const double dx = sx[k] - cx, dy = sy[k] - cy, r2 = dx * dx + dy * dy;
      if (r2 > best_r2) best_r2 = r2, best = k;
    }
    out.push_back(best);
  }
  return out;
}

BorderRelocator::BorderRelocator(const InversionProblem& problem, const double* tx,
                                 const double* ty) {
  const std::vector<int> indices = border_sub_pixels(problem);
  for (int k : indices) {
    if (!std::isfinite(tx[k]) || !std::isfinite(ty[k]))
      throw core::NumericalError("border relocation: traced border sub-pixel " +
                                 std::to_string(k) + " is not finite; got (" +
                                 core::to_string_exact(tx[k]) + ", " +
                                 core::to_string_exact(ty[k]) + "); expected finite");
    border_x_.push_back(tx[k]);
    border_y_.push_back(ty[k]);
    origin_x_ += tx[k];
    origin_y_ += ty[k];
  }
  const int n = static_cast<int>(border_x_.size());
  if (n < 3) return;  // no usable border: relocate() is a no-op
  origin_x_ /= n;
  origin_y_ /= n;
  min_radius_ = std::numeric_limits<double>::infinity();
  border_radius_.resize(n);
  for (int i = 0; i < n; ++i) {
    border_radius_[i] = std::hypot(border_x_[i] - origin_x_, border_y_[i] - origin_y_);
    min_radius_ = std::min(min_radius_, border_radius_[i]);
  }
  try {
    mesh_.emplace_back(border_x_.data(), border_y_.data(), n, 0.0);
  } catch (const core::NumericalError&) {
    // Coincident or collinear traced border points (e.g. a border inside a point-like
    // caustic region): fall back to no relocation rather than rejecting the model.
    mesh_.clear();
  }
}

void BorderRelocator::relocate(double* x, double* y, int count, std::vector<int>* moved) const {
  if (moved) moved->clear();
  if (mesh_.empty()) return;
  const SourceMesh& mesh = mesh_.front();
  int hint = 0;
  for (int i = 0; i < count; ++i) {
    const double dx = x[i] - origin_x_, dy = y[i] - origin_y_;
    const double r2 = dx * dx + dy * dy;
    if (r2 <= min_radius_ * min_radius_) continue;
    // A brute-force AVX-512 search of the ~500 border points instead of the mesh was
    // slower: relocation 2.5 ms against 1.0 (issue 7 item 6).
    hint = mesh.nearest(x[i], y[i], hint);
    const double rb = border_radius_[hint];
    if (r2 > rb * rb) {
      const double factor = rb / std::sqrt(r2);
      x[i] = origin_x_ + factor * dx;
      y[i] = origin_y_ + factor * dy;
      if (moved) moved->push_back(i);
    }
  }
}

}  // namespace sublens::inversion
