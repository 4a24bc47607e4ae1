// Smoothness of a likelihood along a 1-D parameter scan (issue 7 item 2). The paper blames
// its "patchy" posteriors on the nearest-cell (Voronoi) mapping: a small change of the mass
// moves sub-pixels across cell boundaries, so ln Z jumps. Barycentric (Delaunay) weights
// change continuously, so ln Z is continuous in the mass parameters.
//
// roughness = RMS over the interior points of the second difference
//             ln Z[k+1] - 2 ln Z[k] + ln Z[k-1]   (nats, uniform step assumed).
// A smooth curve gives ~ step^2 |ln Z''|, which falls as the step shrinks; a patchy one
// keeps jumps of O(1) nat whatever the step.
// Measured (bench/pixelised_scan.cpp, results/bench/pixelised_scan.json; Table 1-like S/N,
// 30x30 magnification mesh): both mappings are rough - 77 (nearest cell) and 105 nats
// (Delaunay) at a 2e-4" step - and the jumps are in chi^2, not in the regularisation terms:
// as the traced centres move, the Delaunay triangulation flips edges, and the piecewise
// linear interpolant (so M) changes discontinuously at each flip, as the nearest cell does
// at each cell crossing.
#pragma once

#include <span>

namespace sublens::inversion {

// Needs at least 3 values (InputError otherwise).
double scan_roughness(std::span<const double> values);

// The median of |second difference| over the interior points (nats): the roughness between
// the jumps, which a few large ones (the Delaunay flips) do not move as they move the RMS.
// Measured at the 2e-4" step: 55 nats for the nearest cell against 7.8 for Delaunay (whose
// RMS, 105, is its 19 flips of the 99 steps), against ~1.2 from ln Z's curvature alone.
double scan_median_roughness(std::span<const double> values);

}  // namespace sublens::inversion
