// Dense Cholesky A = L L^T that skips structurally zero tiles (a tile-level sparse
// right-looking factorisation). F + H of a pixelised source is 5-10% dense, and its fill
// stays near the diagonal when the source pixels are numbered outward from their centroid
// (solve.cpp sorts them), so most off-diagonal tiles of L stay exactly zero: skipping
// them keeps Eigen's fast dense kernels (GEMM, TRSM, LLT) on the tiles that matter, where
// a scalar sparse Cholesky runs at a few GFlop/s and a full dense one does ~10x the flops.
// Exact: a skipped tile is zero in A and receives no update, so it is zero in L.
// Reads and writes the lower triangle of the column-major `a` (the strict upper triangle
// of diagonal tiles is scratch); on success the lower triangle holds L.
#pragma once

#include <Eigen/Core>

namespace sublens::inversion {

struct TiledCholeskyStats {
  int tiles = 0;          // lower-triangle tiles, diagonal included
  int nonzero_tiles = 0;  // tiles of L that were computed
  double flops = 0;       // floating-point operations of the dense tile kernels as run
};

// Returns false when A is not (numerically) positive definite.
bool tiled_cholesky_in_place(Eigen::MatrixXd& a, int tile_size, TiledCholeskyStats* stats = nullptr);

}  // namespace sublens::inversion
