// Border relocation of traced points (PyAutoArray grid_2d_util.relocated_grid_via_jit_from;
// notes/pyautolens.md §6.1). Rays from near the lens centre are demagnified and land far out
// in the source plane; left alone they stretch the mesh and the PSF-blurred mapping.
//   - border: for every mask edge pixel, its sub-pixel farthest (in the image plane) from
//     the mask centre, traced to the source plane; origin = their mean;
//   - a point whose distance r from the origin exceeds the smallest border radius is paired
//     with its nearest border point b (exact, by a Delaunay walk); if r > |b - origin| the
//     point is moved radially onto that radius.
// Points inside the border are never moved, so for a well-behaved mask this is a no-op.
#pragma once

#include <vector>

#include "inversion/problem.hpp"
#include "inversion/source_mesh.hpp"

namespace sublens::inversion {

class BorderRelocator {
 public:
  // traced_x/y: all traced sub-pixels (problem.sub_pixel_count() of them).
  BorderRelocator(const InversionProblem& problem, const double* traced_x,
                  const double* traced_y);

  // Relocates count points in place; moved (optional) receives the indices of the points
  // it moved, ascending.
  void relocate(double* x, double* y, int count, std::vector<int>* moved = nullptr) const;

  double origin_x() const { return origin_x_; }
  double origin_y() const { return origin_y_; }
  const std::vector<double>& border_x() const { return border_x_; }
  const std::vector<double>& border_y() const { return border_y_; }

 private:
  std::vector<double> border_x_, border_y_, border_radius_;
  double origin_x_ = 0, origin_y_ = 0, min_radius_ = 0;
  std::vector<SourceMesh> mesh_;  // empty when the border has fewer than 3 points
};

// Sub-pixel index (into problem.sub_pixel_x()) of each edge pixel's border sub-pixel.
std::vector<int> border_sub_pixels(const InversionProblem& problem);

}  // namespace sublens::inversion
