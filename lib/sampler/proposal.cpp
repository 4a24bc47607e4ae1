// GCC 12 with -march=native (AVX-512) reports false -W(maybe-)uninitialized inside Eigen's
// inlined decompositions (GCC bug 105593); silence only that here.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"

#include "sampler/proposal.hpp"

#include <cmath>

#include <Eigen/QR>

namespace sublens::sampler {

bool inside_unit_cube(const Vector& unit) {
  for (Eigen::Index i = 0; i < unit.size(); ++i) {
    if (!(unit[i] >= 0.0 && unit[i] <= 1.0)) return false;
  }
  return true;
}

ChainResult propose_cube(int dim, double threshold, const UnitLogLikelihood& log_likelihood,
                         Random& random, std::int64_t max_draws) {
  ChainResult result;
  result.unit.resize(dim);
  for (std::int64_t draw = 0; draw < max_draws; ++draw) {
    for (int i = 0; i < dim; ++i) result.unit[i] = random.uniform();
    result.log_likelihood = log_likelihood(result.unit, result.calls);
    if (result.log_likelihood > threshold) {
      result.moved = true;
      return result;
    }
  }
  return result;
}

ChainResult propose_uniform(const Bound& bound, double threshold,
                            const UnitLogLikelihood& log_likelihood, Random& random,
                            std::int64_t max_draws) {
  ChainResult result;
  for (std::int64_t draw = 0; draw < max_draws; ++draw) {
    Vector unit = bound.sample(random);
    if (!inside_unit_cube(unit)) continue;  // outside the prior: no call
    const double value = log_likelihood(unit, result.calls);
    if (value > threshold) {
      result.unit = std::move(unit);
      result.log_likelihood = value;
      result.moved = true;
      return result;
    }
  }
  return result;
}

namespace {

// A random orthonormal basis (columns): QR of a Gaussian matrix.
Matrix random_basis(int dim, Random& random) {
  Matrix gaussian(dim, dim);
  for (int j = 0; j < dim; ++j)
    for (int i = 0; i < dim; ++i) gaussian(i, j) = random.normal();
  Eigen::HouseholderQR<Matrix> qr(gaussian);
  return qr.householderQ() * Matrix::Identity(dim, dim);
}

// The ellipsoid a chain takes its directions from: one holding the start point, picked at
// random when several do (multi-modal problems keep each mode's own shape); otherwise the
// nearest in Mahalanobis distance.
std::size_t choose_ellipsoid(const Bound& bound, const Vector& start, Random& random) {
  const auto& ellipsoids = bound.ellipsoids();
  std::vector<std::size_t> holding;
  std::size_t nearest = 0;
  double nearest_distance = kInfinity;
  for (std::size_t k = 0; k < ellipsoids.size(); ++k) {
    const double distance = ellipsoids[k].distance2(start);
    if (distance <= 1.0) holding.push_back(k);
    if (distance < nearest_distance) {
      nearest_distance = distance;
      nearest = k;
    }
  }
  if (holding.empty()) return nearest;
  if (holding.size() == 1) return holding.front();
  return holding[random.below(holding.size())];
}

}  // namespace

ChainResult propose_slice(const Bound& bound, const Vector& start, double start_log_likelihood,
                          double threshold, const UnitLogLikelihood& log_likelihood,
                          Random& random, const SliceSettings& settings) {
  ChainResult result;
  const int dim = static_cast<int>(start.size());
  const Ellipsoid& ellipsoid = bound.ellipsoids()[choose_ellipsoid(bound, start, random)];
  Vector current = start;
  double current_log_likelihood = start_log_likelihood;
  Matrix basis;
  const int max_slices = settings.slices * (1 + settings.max_extra_slices_factor);
  auto evaluate = [&](const Vector& unit) {
    if (!inside_unit_cube(unit)) return -kInfinity;
    return log_likelihood(unit, result.calls);
  };
  for (int slice = 0; slice < max_slices; ++slice) {
    if (slice >= settings.slices && result.moved) break;
    if (slice % dim == 0) basis = random_basis(dim, random);
    const Vector direction = ellipsoid.axes() * basis.col(slice % dim);
    // The bracket is a function of the line alone: the chord of the (enlarged) ellipsoid,
    // stepped out by its width while an end is still inside the contour. Every point of the
    // line inside the bracket would build the same bracket, so moves between them are
    // reversible. A point outside it (it stepped out of the bound earlier) cannot use this
    // line and stays put for this slice, which keeps the kernel reversible too.
    double lower = 0.0, upper = 0.0, width = 0.0;
    if (settings.bracket == SliceBracket::kSteppingOut) {
      // The ellipsoid's diameter along the direction (its chord through the centre), so w
      // depends on the direction alone; then Neal's randomly placed interval and limit split.
      double through_lower = 0.0, through_upper = 0.0;
      if (!ellipsoid.chord(ellipsoid.centre(), direction, 1.0, through_lower, through_upper)) continue;
      width = through_upper - through_lower;
      if (!(width > 0.0)) continue;
      lower = -width * random.uniform();
      upper = lower + width;
      const int limit = 2 * settings.max_step_out;
      int left = static_cast<int>(std::floor(limit * random.uniform()));
      int right = limit - 1 - left;
      while (left-- > 0 && evaluate(current + lower * direction) > threshold) lower -= width;
      while (right-- > 0 && evaluate(current + upper * direction) > threshold) upper += width;
    } else {
      if (!ellipsoid.chord(current, direction, 1.0, lower, upper)) continue;
      width = upper - lower;
      if (!(width > 0.0)) continue;
      for (int step = 0; step < settings.max_step_out; ++step) {
        if (!(evaluate(current + lower * direction) > threshold)) break;
        lower -= width;
      }
      for (int step = 0; step < settings.max_step_out; ++step) {
        if (!(evaluate(current + upper * direction) > threshold)) break;
        upper += width;
      }
      if (!(lower < 0.0 && upper > 0.0)) continue;
    }
    // Shrink toward the current point until a draw is inside.
    for (int draw = 0; draw < settings.max_shrink; ++draw) {
      const double t = lower + random.uniform() * (upper - lower);
      const Vector trial = current + t * direction;
      const double value = evaluate(trial);
      if (value > threshold) {
        current = trial;
        current_log_likelihood = value;
        result.moved = true;
        break;
      }
      if (t < 0.0) {
        lower = t;
      } else {
        upper = t;
      }
      if (upper - lower < settings.min_relative_width * width) break;  // collapsed: slice fails
    }
  }
  if (result.moved) {
    result.unit = current;
    result.log_likelihood = current_log_likelihood;
  }
  return result;
}

ChainResult propose_walk(const Bound& bound, const Vector& start, double start_log_likelihood,
                         double threshold, const UnitLogLikelihood& log_likelihood, Random& random,
                         const WalkSettings& settings) {
  ChainResult result;
  const int dim = static_cast<int>(start.size());
  const Ellipsoid& ellipsoid = bound.ellipsoids()[choose_ellipsoid(bound, start, random)];
  Vector current = start;
  double current_log_likelihood = start_log_likelihood;
  const std::int64_t max_steps = static_cast<std::int64_t>(settings.walks) * settings.max_steps_factor;
  std::int64_t steps = 0;
  Vector ball(dim);
  while ((steps < settings.walks || result.accepted == 0) && steps < max_steps) {
    // A uniform point in the unit ball: a normal direction, radius u^(1/d).
    for (int i = 0; i < dim; ++i) ball[i] = random.normal();
    ball *= std::pow(random.uniform(), 1.0 / dim) / ball.norm();
    const Vector trial = current + settings.scale * (ellipsoid.axes() * ball);
    ++steps;
    // Outside the cube the prior is zero: a rejected step without a likelihood call.
    const double value = inside_unit_cube(trial) ? log_likelihood(trial, result.calls) : -kInfinity;
    if (value > threshold) {
      current = trial;
      current_log_likelihood = value;
      ++result.accepted;
    } else {
      ++result.rejected;
    }
  }
  result.moved = result.accepted > 0;
  if (result.moved) {
    result.unit = current;
    result.log_likelihood = current_log_likelihood;
  }
  return result;
}

double adapt_walk_scale(double scale, std::int64_t accepted, std::int64_t rejected, double target,
                        int dim) {
  const std::int64_t total = accepted + rejected;
  if (total == 0) return scale;
  const double fraction = static_cast<double>(accepted) / static_cast<double>(total);
  const double norm = std::max(target, 1.0 - target) * dim;
  return std::min(scale * std::exp((fraction - target) / norm), std::sqrt(static_cast<double>(dim)));
}

}  // namespace sublens::sampler
