// The multiple images of a source-plane point: every theta of a square image-plane region with
// beta(theta) = theta - alpha(theta) = beta0 (the lens equation, paper §2.3 Eq. 2).
// Triangle mapping (Schneider, Ehlers & Falco 1992 §11; Keeton 2001 "gravlens"): the region is
// cut into a grid of triangles, each traced to the source plane, and a triangle whose image
// holds beta0 holds an image inside (the map is continuous). Each candidate is then solved by
// Newton's method with the Jacobian A = d beta / d theta from central differences, and
// candidates that converge to the same point are merged.
// The subhalo stage's positions threshold (model/positions.hpp) is built on these images.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

namespace sublens::lensing {

// alpha at n points (x, y), written to alpha_x, alpha_y (n each; the callee overwrites them).
using DeflectionFunction =
    std::function<void(const double* x, const double* y, std::size_t n, double* alpha_x, double* alpha_y)>;

struct ImagePositionSettings {
  double centre_x = 0, centre_y = 0;  // the region's centre [arcsec]
  double half_extent = 3.0;           // the region is the square of this half-side [arcsec]
  double spacing = 0.02;              // the triangles' grid step [arcsec]
  double tolerance = 1e-7;            // |beta(theta) - beta0| a solution must reach [arcsec]
  double merge_distance = 1e-3;       // solutions closer than this are one image [arcsec]
  double difference_step = 1e-5;      // the Jacobian's central-difference step [arcsec]
  int max_newton_steps = 30;
  // Images with |mu| below this are dropped: the demagnified central image of a cored lens,
  // which the data do not show (the paper masks it, §3.1). 0.1 as PyAutoLens's PointSolver
  // magnification_threshold.
  double min_abs_magnification = 0.1;
};

struct ImagePosition {
  double x = 0, y = 0;
  double magnification = 0;    // 1 / det A (negative for a saddle-point image)
  double source_residual = 0;  // |beta(theta) - beta0| at the solution [arcsec]
};

// The images, sorted by |mu| (brightest first). Throws core::InputError for settings that
// describe no grid (non-positive spacing or extent, or more than 4e6 triangle nodes).
std::vector<ImagePosition> image_positions(const DeflectionFunction& deflections, double source_x,
                                           double source_y, const ImagePositionSettings& settings = {});

}  // namespace sublens::lensing
