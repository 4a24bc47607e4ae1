// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 GEBP kernel.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

#include "inversion/tiled_cholesky.hpp"

#include <algorithm>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Dense>

namespace sublens::inversion {

bool tiled_cholesky_in_place(Eigen::MatrixXd& a, int tile_size, TiledCholeskyStats* stats) {
  const int n = static_cast<int>(a.rows());
  const int b = std::max(1, tile_size);
  const int tiles = (n + b - 1) / b;
  auto begin = [&](int t) { return t * b; };
  auto size = [&](int t) { return std::min(b, n - t * b); };
  // Which lower tiles of A are non-zero.
  std::vector<char> nonzero(static_cast<std::size_t>(tiles) * tiles, 0);
  auto flag = [&](int i, int j) -> char& { return nonzero[static_cast<std::size_t>(j) * tiles + i]; };
  for (int c = 0; c < n; ++c) {
    const double* column = a.data() + static_cast<std::size_t>(c) * n;
    const int tc = c / b;
    for (int ti = tc; ti < tiles; ++ti) {
      if (flag(ti, tc)) continue;
      const int r0 = std::max(c, begin(ti)), r1 = begin(ti) + size(ti);
      for (int r = r0; r < r1; ++r)
        if (column[r] != 0.0) {
          flag(ti, tc) = 1;
          break;
        }
    }
  }
  Eigen::MatrixXd inverse, product;
  // Kernel flop counts (LLT and the triangular inverse b^3/3 each, a product 2 m n k, a
  // symmetric rank update n^2 k), so that the bench can set the factorisation's rate
  // against the core's dense-product rate.
  double flops = 0;
  for (int k = 0; k < tiles; ++k) {
    const double bk = size(k);
    auto diagonal = a.block(begin(k), begin(k), size(k), size(k));
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(diagonal);
    if (llt.info() != Eigen::Success) return false;
    flops += bk * bk * bk / 3.0;
    const Eigen::Ref<const Eigen::MatrixXd> lkk = diagonal;
    // panel <- panel L_kk^-T for the rows from the first to the last non-zero tile, as one
    // matrix product with the explicit inverse (zero tiles stay exactly zero): Eigen's
    // triangular solves ran well below its product kernel. Bench likelihood, 3 interleaved
    // rounds of 30 calls on a loaded machine, factorisation CPU minima 4.5-4.7 ms against
    // 4.9-5.2 (medians 4.7-5.0 against 5.4-5.6); one tall triangular solve instead of one per
    // tile was not faster, nor one product per column strip for the trailing update (issue
    // 7 item 6), nor products instead of rank updates on the diagonal tiles (3.7 against 3.5),
    // nor 72-wide tiles (a multiple of Eigen's 24-row kernel; 4.3 against 4.2). The inverse
    // of a diagonal tile of an SPD matrix has error ~cond(L_kk) eps, cond(L_kk) = sqrt(cond)
    // (tested on a condition number > 1e8).
    int first = -1, last = -1;
    for (int i = k + 1; i < tiles; ++i)
      if (flag(i, k)) last = i, first = first < 0 ? i : first;
    if (first >= 0) {
      inverse.setIdentity(size(k), size(k));
      lkk.triangularView<Eigen::Lower>().solveInPlace(inverse);
      auto panel = a.block(begin(first), begin(k), begin(last) + size(last) - begin(first), size(k));
      product.noalias() = panel * inverse.transpose();
      panel = product;
      flops += bk * bk * bk / 3.0 + 2.0 * static_cast<double>(panel.rows()) * bk * bk;
    }
    for (int j = k + 1; j < tiles; ++j) {
      if (!flag(j, k)) continue;
      const auto ljk = a.block(begin(j), begin(k), size(j), size(k));
      for (int i = j; i < tiles; ++i) {
        if (!flag(i, k)) continue;
        const auto lik = a.block(begin(i), begin(k), size(i), size(k));
        auto target = a.block(begin(i), begin(j), size(i), size(j));
        if (i == j) {
          target.selfadjointView<Eigen::Lower>().rankUpdate(lik, -1.0);
          flops += static_cast<double>(size(i)) * size(i) * bk;
        } else {
          target.noalias() -= lik * ljk.transpose();
          flops += 2.0 * size(i) * size(j) * bk;
        }
        flag(i, j) = 1;
      }
    }
  }
  if (stats) {
    stats->tiles = tiles * (tiles + 1) / 2;
    stats->flops = flops;
    stats->nonzero_tiles = 0;
    for (int j = 0; j < tiles; ++j)
      for (int i = j; i < tiles; ++i) stats->nonzero_tiles += flag(i, j);
  }
  return true;
}

}  // namespace sublens::inversion
