// GCC 12 with -march=native (AVX-512) reports false -W(maybe-)uninitialized inside Eigen's
// inlined decompositions (GCC bug 105593); silence only that here.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"

#include "sampler/cluster.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace sublens::sampler {

double ellipsoid_separation(const Ellipsoid& first, const Ellipsoid& second) {
  const Vector delta = second.centre() - first.centre();
  const Matrix& a = first.shape();
  const Matrix& b = second.shape();
  auto value = [&](double s) {
    const Matrix m = a / (1.0 - s) + b / s;
    return delta.dot(m.ldlt().solve(delta));
  };
  // Golden-section search for the maximum of a concave function on (0, 1).
  const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
  double lo = 1e-9, hi = 1.0 - 1e-9;
  double x1 = hi - ratio * (hi - lo), x2 = lo + ratio * (hi - lo);
  double f1 = value(x1), f2 = value(x2);
  for (int it = 0; it < 60 && hi - lo > 1e-7; ++it) {
    if (f1 < f2) {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + ratio * (hi - lo);
      f2 = value(x2);
    } else {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - ratio * (hi - lo);
      f1 = value(x1);
    }
  }
  return std::max(f1, f2);
}

Ellipsoid pooled_ellipsoid(const Matrix& group, const Matrix& pooled) {
  const int d = static_cast<int>(group.rows());
  const Vector mean = group.rowwise().mean();
  const Ellipsoid unit(mean, pooled);
  double farthest = static_cast<double>(d);
  for (Eigen::Index j = 0; j < group.cols(); ++j) farthest = std::max(farthest, unit.distance2(group.col(j)) / (1.0 - 1e-3));
  return Ellipsoid(mean, pooled * farthest);
}

Matrix pooled_within_covariance(const Matrix& points, const std::vector<int>& labels) {
  const int d = static_cast<int>(points.rows());
  const int clusters = 1 + *std::max_element(labels.begin(), labels.end());
  std::vector<Vector> sum(static_cast<std::size_t>(clusters), Vector::Zero(d));
  std::vector<int> count(static_cast<std::size_t>(clusters), 0);
  for (Eigen::Index j = 0; j < points.cols(); ++j) {
    sum[static_cast<std::size_t>(labels[static_cast<std::size_t>(j)])] += points.col(j);
    ++count[static_cast<std::size_t>(labels[static_cast<std::size_t>(j)])];
  }
  Matrix scatter = Matrix::Zero(d, d);
  for (Eigen::Index j = 0; j < points.cols(); ++j) {
    const auto c = static_cast<std::size_t>(labels[static_cast<std::size_t>(j)]);
    const Vector offset = points.col(j) - sum[c] / count[c];
    scatter += offset * offset.transpose();
  }
  return scatter / static_cast<double>(points.cols());
}

namespace {

Matrix columns(const Matrix& points, const std::vector<int>& indices) {
  Matrix out(points.rows(), static_cast<Eigen::Index>(indices.size()));
  for (std::size_t k = 0; k < indices.size(); ++k) out.col(static_cast<Eigen::Index>(k)) = points.col(indices[k]);
  return out;
}

// Lloyd's 2-means on `white` (columns) from two centres; labels 0/1. False if one empties.
bool two_means(const Matrix& white, Vector centre_a, Vector centre_b, int iterations,
               std::vector<char>& label) {
  const Eigen::Index n = white.cols();
  label.assign(static_cast<std::size_t>(n), 0);
  for (int it = 0; it < iterations; ++it) {
    bool changed = false;
    for (Eigen::Index j = 0; j < n; ++j) {
      const char assign =
          (white.col(j) - centre_a).squaredNorm() <= (white.col(j) - centre_b).squaredNorm() ? 0 : 1;
      changed = changed || assign != label[static_cast<std::size_t>(j)] || it == 0;
      label[static_cast<std::size_t>(j)] = assign;
    }
    Vector sum_a = Vector::Zero(white.rows()), sum_b = Vector::Zero(white.rows());
    int count_a = 0, count_b = 0;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (label[static_cast<std::size_t>(j)] == 0) {
        sum_a += white.col(j);
        ++count_a;
      } else {
        sum_b += white.col(j);
        ++count_b;
      }
    }
    if (count_a == 0 || count_b == 0) return false;
    centre_a = sum_a / count_a;
    centre_b = sum_b / count_b;
    if (!changed) break;
  }
  return true;
}

// The best separated split of `group` (indices into points), or false.
bool split_group(const Matrix& points, const std::vector<int>& group, const ClusterSettings& settings,
                 int min_points, Random& random, std::vector<int>& first, std::vector<int>& second) {
  const int n = static_cast<int>(group.size());
  const int d = static_cast<int>(points.rows());
  if (n < 2 * min_points || n <= 2 * d) return false;
  const Matrix x = columns(points, group);
  const Vector mean = x.rowwise().mean();
  const Matrix centred = x.colwise() - mean;
  const Matrix covariance = centred * centred.transpose() / static_cast<double>(n);
  // Whitening by the group's covariance (eigenvalues floored as in the bounds).
  Eigen::SelfAdjointEigenSolver<Matrix> eigen(covariance);
  if (eigen.info() != Eigen::Success) return false;
  Vector values = eigen.eigenvalues();
  const double largest = std::max(values.maxCoeff(), 1e-300);
  for (int i = 0; i < d; ++i) values[i] = std::max(values[i], 1e-11 * largest);
  const Matrix to_white = values.cwiseSqrt().cwiseInverse().asDiagonal() * eigen.eigenvectors().transpose();
  const Matrix white = to_white * centred;
  // Starts: the ends of the major axis in the unit cube (in whitened coordinates), then
  // k-means++-style pairs (a random point, then one drawn with probability ~ distance^2).
  std::vector<std::pair<Vector, Vector>> starts;
  {
    const Vector major = eigen.eigenvectors().col(d - 1) * std::sqrt(values[d - 1]);
    starts.emplace_back(to_white * major, -(to_white * major));
  }
  for (int s = 0; s < settings.random_starts; ++s) {
    const int a = static_cast<int>(random.below(static_cast<std::uint64_t>(n)));
    std::vector<double> cumulative(static_cast<std::size_t>(n));
    double total = 0.0;
    for (int j = 0; j < n; ++j) {
      total += (white.col(j) - white.col(a)).squaredNorm();
      cumulative[static_cast<std::size_t>(j)] = total;
    }
    const double pick = random.uniform() * total;
    const int b = static_cast<int>(std::lower_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin());
    starts.emplace_back(white.col(a), white.col(std::min(b, n - 1)));
  }
  double best = 1.0;  // disjoint: the separation must exceed 1
  bool found = false;
  std::vector<char> label;
  for (const auto& [ca, cb] : starts) {
    if (!two_means(white, ca, cb, settings.kmeans_iterations, label)) continue;
    std::vector<int> part_a, part_b;
    for (int j = 0; j < n; ++j) (label[static_cast<std::size_t>(j)] == 0 ? part_a : part_b).push_back(j);
    if (static_cast<int>(part_a.size()) < min_points || static_cast<int>(part_b.size()) < min_points) continue;
    std::vector<int> half(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) half[static_cast<std::size_t>(j)] = label[static_cast<std::size_t>(j)];
    const Matrix pooled = pooled_within_covariance(x, half);
    auto ellipsoid_of = [&](const std::vector<int>& part) {
      const Matrix own = columns(x, part);
      return (static_cast<int>(part.size()) > d ? bounding_ellipsoid(own) : pooled_ellipsoid(own, pooled))
          .scaled(settings.enlarge);
    };
    const Ellipsoid ea = ellipsoid_of(part_a), eb = ellipsoid_of(part_b);
    const double separation = ellipsoid_separation(ea, eb);
    if (separation > best) {
      best = separation;
      found = true;
      first.clear();
      second.clear();
      for (int j : part_a) first.push_back(group[static_cast<std::size_t>(j)]);
      for (int j : part_b) second.push_back(group[static_cast<std::size_t>(j)]);
    }
  }
  return found;
}

}  // namespace

std::vector<int> find_clusters(const Matrix& points, const ClusterSettings& settings, Random& random,
                               const std::vector<int>& previous) {
  const int n = static_cast<int>(points.cols());
  const int d = static_cast<int>(points.rows());
  const int min_points = std::max(2, settings.min_points);
  std::vector<std::vector<int>> done, pending;
  if (static_cast<int>(previous.size()) == n && n > 0) {
    // The old clusters, merged while any two of their ellipsoids intersect.
    const int old = 1 + *std::max_element(previous.begin(), previous.end());
    std::vector<std::vector<int>> groups(static_cast<std::size_t>(old));
    for (int j = 0; j < n; ++j) groups[static_cast<std::size_t>(previous[static_cast<std::size_t>(j)])].push_back(j);
    groups.erase(std::remove_if(groups.begin(), groups.end(), [](const std::vector<int>& g) { return g.empty(); }),
                 groups.end());
    bool merged = true;
    while (merged && groups.size() > 1) {
      merged = false;
      std::vector<int> labels(static_cast<std::size_t>(n));
      for (std::size_t g = 0; g < groups.size(); ++g)
        for (int j : groups[g]) labels[static_cast<std::size_t>(j)] = static_cast<int>(g);
      const Matrix pooled = pooled_within_covariance(points, labels);
      std::vector<Ellipsoid> ellipsoids;
      for (const auto& g : groups) {
        const Matrix own = columns(points, g);
        ellipsoids.push_back((static_cast<int>(g.size()) > d ? bounding_ellipsoid(own) : pooled_ellipsoid(own, pooled))
                                 .scaled(settings.enlarge));
      }
      for (std::size_t a = 0; a < groups.size() && !merged; ++a) {
        for (std::size_t b = a + 1; b < groups.size() && !merged; ++b) {
          if (ellipsoid_separation(ellipsoids[a], ellipsoids[b]) <= 1.0) {
            groups[a].insert(groups[a].end(), groups[b].begin(), groups[b].end());
            groups.erase(groups.begin() + static_cast<std::ptrdiff_t>(b));
            merged = true;
          }
        }
      }
    }
    pending = std::move(groups);
  } else {
    std::vector<int> all(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) all[static_cast<std::size_t>(j)] = j;
    pending.push_back(std::move(all));
  }
  while (!pending.empty()) {
    std::vector<int> group = std::move(pending.back());
    pending.pop_back();
    std::vector<int> first, second;
    if (static_cast<int>(done.size() + pending.size()) + 2 <= settings.max_clusters &&
        split_group(points, group, settings, min_points, random, first, second)) {
      pending.push_back(std::move(first));
      pending.push_back(std::move(second));
    } else {
      done.push_back(std::move(group));
    }
  }
  // Labels ordered by each cluster's smallest point index.
  std::sort(done.begin(), done.end(), [](const std::vector<int>& a, const std::vector<int>& b) {
    return *std::min_element(a.begin(), a.end()) < *std::min_element(b.begin(), b.end());
  });
  std::vector<int> labels(static_cast<std::size_t>(n), 0);
  for (std::size_t c = 0; c < done.size(); ++c) {
    for (int j : done[c]) labels[static_cast<std::size_t>(j)] = static_cast<int>(c);
  }
  return labels;
}

}  // namespace sublens::sampler
