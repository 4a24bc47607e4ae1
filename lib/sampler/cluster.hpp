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
// kept when both halves hold at least min_points points and their bounding ellipsoids
// (bounding_ellipsoid, axes times `enlarge`) are disjoint. Each kept half is split again.
// Halves of one connected contour always leave their ellipsoids overlapping (each is blown
// up to hold its farthest point, ~sqrt(d) standard deviations in d dimensions), so a split
// needs a real gap of several of the halves' own widths.
#pragma once

#include <vector>

#include "sampler/ellipsoid.hpp"
#include "sampler/random.hpp"

namespace sublens::sampler {

struct ClusterSettings {
  int min_points = 0;        // smallest cluster; 0 = d + 1 (a full-rank covariance)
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

// A cluster label in [0, clusters) for every column of `points` (unit-cube live points);
// labels are ordered by each cluster's first point, so one cluster gives all zeros.
std::vector<int> find_clusters(const Matrix& points, const ClusterSettings& settings, Random& random);

}  // namespace sublens::sampler
