// One pixelised-source likelihood evaluation (paper §3.1.2; Warren & Dye 2003; Suyu et al.
// 2006; Nightingale et al. 2018; formulas and the paper software's choices in
// notes/pyautolens.md §6):
//   1. border relocation of the traced sub-pixels and source centres (settings.use_border);
//   2. Delaunay mesh of the centres (neighbours; degenerate meshes are rejected);
//   3. mapping matrix M[i, j] = sum over sub-pixels of pixel i of their weight on source
//      pixel j / sub_grid^2 (nearest cell: weight 1; Delaunay: barycentric weights);
//   4. blurred mapping matrix B = P M among the masked pixels;
//   5. D = B^T N^-2 d, F = B^T N^-2 B (dense lower-triangle rank-1 accumulation);
//   6. regularisation H (regularisation.hpp) with eps = 1e-8 on its diagonal;
//   7. Cholesky of F + H (settings.solver; source pixels numbered internally outward from
//      their centroid, results returned in the caller's order), s = (F + H)^-1 D,
//      ln det(F + H) = 2 sum ln L_ii; ln det H by a sparse Cholesky of H, or for strong
//      regularisation by the grounded-Laplacian identity (solve.cpp);
//   8. ln Z = -1/2 [chi^2 + s^T H s + ln det(F + H) - ln det H + sum ln(2 pi sigma^2)],
//      chi^2 = sum ((d - B s) / sigma)^2.
// Degenerate evaluations (fewer than 3 source pixels, coincident or collinear centres,
// non-finite traced points, a non-positive-definite F + H, a singular H, a uniform solution)
// throw core::NumericalError with a message naming what failed: the sampler treats the point
// as rejected. No output is ever NaN.
//
// Thread safety: solve() reads the (immutable) problem and writes only into the workspace
// it is given; give each thread its own InversionWorkspace (or none: a local one is used).
// A workspace caches buffers and the symbolic factorisation, reused when the sparsity
// pattern of the next call is the same, and steps 1-5 (F, D, M, B, the mesh), reused when
// the traced sub-pixels and centres are the same as the previous call's
// (settings.reuse_unchanged_tracing).
#pragma once

#include <memory>
#include <vector>

#include "inversion/pixelisation.hpp"
#include "inversion/problem.hpp"
#include "inversion/regularisation.hpp"
#include "inversion/source_mesh.hpp"
#include "inversion/tiled_cholesky.hpp"

namespace sublens::inversion {

// CPU time of this thread in each stage of the evaluation [ms] (CLOCK_THREAD_CPUTIME_ID:
// robust on a shared machine where wall time measures the scheduler).
struct StageTimes {
  double relocation = 0;      // border relocation
  double mesh = 0;            // Delaunay triangulation and neighbour graph
  double mapping = 0;         // M (nearest cell or barycentric)
  double blurring = 0;        // B = P M
  double curvature = 0;       // D and F
  double regularisation = 0;  // H, added into F
  double factorisation = 0;   // Cholesky of F + H (with symbolic analysis when needed)
  double determinants = 0;    // Cholesky of H, both log dets
  double evidence = 0;        // solve, model image, chi^2, s^T H s
  double total = 0;
};

struct InversionResult {
  double log_evidence = 0;
  double chi2 = 0;
  double regularisation_term = 0;      // s^T H s
  double log_det_curvature_reg = 0;    // ln det(F + H)
  double log_det_reg = 0;              // ln det H
  double noise_normalisation = 0;      // sum ln(2 pi sigma^2)
  std::vector<double> source_values;   // s, per source pixel [e-/pixel/s]
  std::vector<double> model_image;     // B s per masked pixel
  Points source_centres;               // the centres after border relocation
  int symbolic_analyses = 0;           // 0 when the cached symbolic analysis was reused
  bool reused_tracing = false;         // steps 1-5 reused (settings.reuse_unchanged_tracing)
  TiledCholeskyStats factor_tiles;     // the tiled solver's tile counts and flops (else zero)
  StageTimes times;
};

class InversionWorkspace {
 public:
  InversionWorkspace();
  ~InversionWorkspace();
  InversionWorkspace(const InversionWorkspace&) = delete;
  InversionWorkspace& operator=(const InversionWorkspace&) = delete;
  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// traced_x/y: problem.sub_pixel_count() traced sub-pixel positions (problem's order);
// centres: traced source pixel centres (from pixelisation.hpp, traced by the caller).
InversionResult solve(const InversionProblem& problem, const double* traced_x,
                      const double* traced_y, const Points& centres,
                      const Regularisation& regularisation, InversionWorkspace* workspace = nullptr);

// Steps 1-4 alone, for tests and diagnostics: the (relocated) mesh, M and B.
struct MappingOperators {
  Points source_centres;
  SparseRows mapping;  // M, rows = masked pixels
  SparseRows blurred;  // B = P M
};
MappingOperators mapping_operators(const InversionProblem& problem, const double* traced_x,
                                   const double* traced_y, const Points& centres);

}  // namespace sublens::inversion
