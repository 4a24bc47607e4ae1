// Separated groups ("clusters") of live points, for the nested sampler's per-cluster volume
// bookkeeping (PolyChord, Handley, Hobson & Lasenby 2015b §3: once the live points fall apart
// into separated groups, each group's prior volume is tracked on its own and a new point is
// born in a group chosen with probability proportional to that volume; the idea of calling
// groups separated when their bounding ellipsoids do not intersect is MultiNest's mode
// separation, Feroz, Hobson & Bridges 2009 §5.2). Our own algorithm:
//
// A group (at least 2 min_points points) is split in two by 2-means in the coordinates
// whitened by the group's own covariance, from several starts (the two ends of the group's
// major axis in the unit cube and k-means++-style random pairs); a candidate partition is
// kept when both halves hold at least min_points points and their ellipsoids (axes times
// `enlarge`) are disjoint. A half of at least d + 1 points has its bounding ellipsoid; a
// smaller one (a mode found while it holds few points, as a narrow mode does while a wide one
// fills most of the volume) has pooled_ellipsoid's, the two halves' pooled within-half
// covariance scaled to hold its points and at least d (a typical point's Mahalanobis^2), so a
// lone outlier needs a gap of ~sqrt(d) widths. Only groups of more than 2 d points are split
// (so the pooled covariance is full rank), each kept half again. With `previous` labels the
// old clusters are the start: any two whose ellipsoids now intersect are merged, the rest
// kept (a 2-means split found at one rebuild is not lost at the next by an unlucky start). Halves of one
// connected contour always leave their ellipsoids overlapping (each is blown up to hold its
// farthest point, ~sqrt(d) standard deviations in d dimensions), so a split needs a real gap
// of several of the halves' own widths.
#pragma once

#include <vector>

#include "sampler/ellipsoid.hpp"
#include "sampler/random.hpp"

namespace sublens::sampler {

struct ClusterSettings {
  int min_points = 3;        // smallest cluster
  double enlarge = 1.0;      // the ellipsoids' axes times this in the disjointness test
  int random_starts = 4;     // k-means++ starts besides the major-axis one
  int kmeans_iterations = 20;
  int max_clusters = 8;
};

// Alfano & Greer (2003)'s test for two ellipsoids {(x - a)^T A^-1 (x - a) <= 1} (shape
// matrices A, B): they are disjoint iff max over s in (0, 1) of
//   (b - a)^T [A / (1 - s) + B / s]^-1 (b - a)
// exceeds 1 (the function is concave in s; golden-section search). Returns that maximum.
double ellipsoid_separation(const Ellipsoid& first, const Ellipsoid& second);

// The ellipsoid of a small group: centred on its mean, shaped as `pooled` (a within-group
// covariance), scaled so its farthest point is just inside and Mahalanobis^2 d at least.
Ellipsoid pooled_ellipsoid(const Matrix& group, const Matrix& pooled);

// The ML covariance of the points about their own cluster's mean (labels in [0, clusters)).
Matrix pooled_within_covariance(const Matrix& points, const std::vector<int>& labels);

// A cluster label in [0, clusters) for every column of `points` (unit-cube live points);
// labels are ordered by each cluster's first point, so one cluster gives all zeros.
std::vector<int> find_clusters(const Matrix& points, const ClusterSettings& settings, Random& random,
                               const std::vector<int>& previous = {});

}  // namespace sublens::sampler
