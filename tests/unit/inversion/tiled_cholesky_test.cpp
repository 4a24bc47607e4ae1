// The tile-skipping Cholesky against Eigen's dense LLT on banded and scattered SPD matrices.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <random>

#include <Eigen/Dense>

#include "inversion/tiled_cholesky.hpp"
#include "support/test_support.hpp"

namespace sublens::inversion {
namespace {

// A random SPD matrix whose entries vanish beyond the given bandwidth, plus a few
// long-range couplings (which create fill the tile flags must follow).
Eigen::MatrixXd random_spd(int n, int bandwidth, int far_couplings, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_int_distribution<int> index(0, n - 1);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  for (int c = 0; c < n; ++c)
    for (int r = c + 1; r < std::min(n, c + bandwidth + 1); ++r) a(r, c) = a(c, r) = 0.3 * normal(rng);
  for (int k = 0; k < far_couplings; ++k) {
    const int r = index(rng), c = index(rng);
    if (r != c) a(r, c) = a(c, r) = 0.3 * normal(rng);
  }
  for (int i = 0; i < n; ++i) a(i, i) = a.row(i).cwiseAbs().sum() + 1.0;  // diagonally dominant
  return a;
}

TEST(InversionTiledCholesky, MatchesDenseLltAndSkipsZeroTiles) {
  for (int far : {0, 5}) {
    const Eigen::MatrixXd a = random_spd(300, 20, far, 3 + far);
    Eigen::MatrixXd tiled = a;
    TiledCholeskyStats stats;
    ASSERT_TRUE(tiled_cholesky_in_place(tiled, 32, &stats));
    const Eigen::MatrixXd expected = Eigen::LLT<Eigen::MatrixXd>(a).matrixL();
    const Eigen::MatrixXd got = tiled.triangularView<Eigen::Lower>();
    EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-12 * expected.cwiseAbs().maxCoeff());
    EXPECT_EQ(stats.tiles, 10 * 11 / 2);
    if (far == 0) {
      EXPECT_LE(stats.nonzero_tiles, 10 + 9);  // the band touches two tile diagonals
    }
    EXPECT_LT(stats.nonzero_tiles, stats.tiles);
  }
}

// The flop count the bench turns into a rate: a full 2 x 2 tiling of size b runs two LLTs
// (b^3/3 each), one triangular inverse (b^3/3), one b x b panel product (2 b^3) and one
// symmetric rank update (b^3): 4 b^3. A block-diagonal matrix skips the panel and the update.
TEST(InversionTiledCholesky, CountsTheFlopsOfTheKernelsItRuns) {
  const int b = 24;
  const Eigen::MatrixXd full = random_spd(2 * b, 2 * b, 0, 11);
  Eigen::MatrixXd a = full;
  TiledCholeskyStats stats;
  ASSERT_TRUE(tiled_cholesky_in_place(a, b, &stats));
  EXPECT_EQ(stats.nonzero_tiles, 3);
  EXPECT_DOUBLE_EQ(stats.flops, 4.0 * b * b * b);
  Eigen::MatrixXd diagonal = full;
  diagonal.block(b, 0, b, b).setZero();
  diagonal.block(0, b, b, b).setZero();
  a = diagonal;
  ASSERT_TRUE(tiled_cholesky_in_place(a, b, &stats));
  EXPECT_EQ(stats.nonzero_tiles, 2);
  EXPECT_DOUBLE_EQ(stats.flops, 2.0 * b * b * b / 3.0);
}

// An ill-conditioned system like F + H with a weak data term: a 1-D graph Laplacian plus
// eps = 1e-8 on the diagonal plus a small random PSD term (condition number > 1e8). The
// panels use the diagonal tiles' explicit inverses, so the log determinant and the
// solution are checked against the dense LLT at the accuracy solve() needs.
TEST(InversionTiledCholesky, IllConditionedSystemMatchesDenseLlt) {
  const int n = 256;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i + 1 < n; ++i) a(i, i) += 1, a(i + 1, i + 1) += 1, a(i, i + 1) -= 1, a(i + 1, i) -= 1;
  a.diagonal().array() += 1e-8;
  Eigen::MatrixXd g(n, 3);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) g(i, c) = i % 37 < 6 ? 1e-5 * normal(rng) : 0.0;
  a += g * g.transpose();
  const Eigen::VectorXd eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(a).eigenvalues();
  ASSERT_GT(eigenvalues[n - 1] / eigenvalues[0], 1e8);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) b[i] = normal(rng);
  const Eigen::LLT<Eigen::MatrixXd> dense(a);
  const Eigen::VectorXd expected = dense.solve(b);
  const double expected_log_det = 2 * dense.matrixLLT().diagonal().array().log().sum();
  Eigen::MatrixXd tiled = a;
  ASSERT_TRUE(tiled_cholesky_in_place(tiled, 64));
  const double log_det = 2 * tiled.diagonal().array().log().sum();
  Eigen::VectorXd x = tiled.triangularView<Eigen::Lower>().solve(b);
  tiled.triangularView<Eigen::Lower>().transpose().solveInPlace(x);
  EXPECT_TRUE(sublens::testing::IsClose(log_det, expected_log_det, 1e-10));
  EXPECT_LT((x - expected).norm(), 1e-6 * expected.norm());
  EXPECT_LT((a * x - b).norm(), 1e-8 * b.norm());
}

TEST(InversionTiledCholesky, ReportsIndefiniteMatrices) {
  Eigen::MatrixXd a = random_spd(100, 5, 0, 9);
  a(70, 70) = -1.0;
  EXPECT_FALSE(tiled_cholesky_in_place(a, 16));
}

}  // namespace
}  // namespace sublens::inversion
