// Settings of a pixelised source inversion (paper §3.1.2; notes/pyautolens.md §6).
// Every numerical knob of lib/inversion lives here with its default and the reason for it.
#pragma once

namespace sublens::inversion {

// How a traced image sub-pixel hands its light to the source pixels.
enum class Interpolation {
  kNearestCell,  // the paper's software: all of it to the nearest centre (Voronoi cell)
  kDelaunay,     // barycentric weights over the enclosing Delaunay triangle (continuous)
};

// Which factorisation solves (F + H) s = D. All give the same numbers to round-off;
// bench/inversion.cpp measures which is fastest. On the Table 1-size bench problem (1018
// source pixels, F 8% dense, 25% fill) with reference BLAS: tiled 3.4 ms, Eigen dense LLT
// 8.8, Eigen simplicial 8.5, CHOLMOD simplicial 9.6, CHOLMOD supernodal 10 (CPU ms, loaded
// machine); the sparse ones add a 2-3 ms symbolic analysis whenever the pattern changes.
// An optimised BLAS does not change the choice (measured with Debian's OpenBLAS 0.3.21
// serial, issue 7 item 6; its kernels for this CPU are the AVX2 "Haswell" ones): dense
// dpotrf 6.7-9.3 ms; CHOLMOD supernodal 23.7 MFlop after AMD (lnz 24% of the dense lower
// triangle), factorised in 2.1-3.4 ms (7-11 GFlop/s: small fronts), plus 0.9 ms symbolic
// analysis with a reused permutation or 2.4 ms with a fresh AMD ordering per new pattern,
// against 3.4-4.3 ms for the tiled factorisation; METIS / NESDIS orderings give 28 MFlop
// and cost 14-16 ms to compute. So no BLAS dependency is taken.
enum class Solver {
  kTiled,              // dense tiles, zero tiles skipped (tiled_cholesky.hpp; default)
  kDense,              // Eigen LLT on the whole dense lower triangle
  kEigenSimplicial,    // Eigen SimplicialLLT, AMD ordering, symbolic analysis reused
  kCholmodSimplicial,  // CHOLMOD simplicial through Eigen's CholmodSupport
  kCholmodSupernodal,  // CHOLMOD supernodal (BLAS-bound)
};

struct InversionSettings {
  // Image sub-grid of the inversion: sub_grid^2 traced points per masked pixel
  // (PyAutoLens Dec 2021 SettingsImaging: sub_size_inversion = 4; paper Table 1 uses 4x4).
  int sub_grid = 4;

  Interpolation interpolation = Interpolation::kNearestCell;
  Solver solver = Solver::kTiled;
  // Tile side of Solver::kTiled (bench/inversion.cpp measures 24-128): 32 factorises the bench
  // problems 0.3-0.5 ms faster than 64 (eBPL call: 3.40-3.43 against 3.70-3.89 ms, interleaved;
  // same ln Z to the printed 1e-9), 16 is 1.5 ms slower.
  int cholesky_tile = 32;

  // Reuse steps 1-5 of solve.hpp (relocation, mesh, M, B, F and D) when a call's traced
  // sub-pixels and centres equal the previous call's on the same workspace, exactly (a
  // search with the mass fixed samples only the regularisation: its calls then cost the
  // factorisation and the evidence alone). Off only to time those steps (bench/inversion.cpp).
  bool reuse_unchanged_tracing = true;

  // Border relocation of traced points outside the traced mask edge (PyAutoLens
  // use_border = True); stops demagnified central rays from stretching the mesh.
  bool use_border = true;

  // Added to H's diagonal so that ln det H exists (PyAutoArray regularisation).
  double regularisation_diagonal = 1e-8;

  // ln det H switches from a direct Cholesky to the grounded-Laplacian identity when every
  // Laplacian edge weight exceeds this multiple of regularisation_diagonal (solve.cpp):
  // lambda >= 10 for the default eps, where the direct pivot error (~1e-16 lambda^2 / eps)
  // would pass ~1e-6 nats.
  double grounded_log_det_ratio = 1e10;

  // Two source-pixel centres closer than this [arcsec] count as coincident: the mesh
  // degenerates (a zero-length Delaunay edge), so the evaluation is rejected.
  double coincident_tolerance = 1e-10;

  // PyAutoArray's check_solution: a reconstruction whose values all agree within this
  // absolute tolerance is rejected as degenerate (set <= 0 to disable).
  double uniform_solution_tolerance = 1e-4;

  // A greedy walk that has not terminated after this many steps per mesh vertex falls back
  // to a brute-force search (only reached through round-off on degenerate meshes).
  int walk_steps_per_vertex = 4;
};

}  // namespace sublens::inversion
