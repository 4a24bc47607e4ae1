// The inversion's evidence against a dense Eigen implementation of the same formula written
// here (Suyu et al. 2006 eq. 19; notes/pyautolens.md §6.3), reconstruction quality,
// preference for the true lens, thread safety and the rejection of degenerate inputs.
// GCC 12 false -Wmaybe-uninitialized in Eigen's AVX-512 GEBP kernel (dense products/LLT).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <thread>

#include <Eigen/Dense>

#include "core/error.hpp"
#include "inversion/fixture.hpp"
#include "inversion/scan.hpp"
#include "inversion/source_mesh.hpp"
#include "support/test_support.hpp"

namespace sublens::inversion {
namespace {

using testing::Lens;
using testing::SmallProblemSpec;
using sublens::testing::IsClose;

struct DenseReference {
  double log_evidence, chi2, regularisation_term, log_det_system, log_det_reg;
};

// Everything dense; mapping_matrix is M (pixels x source pixels).
DenseReference dense_reference(const InversionProblem& problem, const Eigen::MatrixXd& mapping,
                               const SourceMesh& mesh, const Regularisation& reg) {
  const ImagePlane& im = problem.image();
  const int n = problem.pixel_count(), s_count = static_cast<int>(mapping.cols());
  // PSF among masked pixels: light at k lands on i = k + (dx, dy) with K[hy+dy][hx+dx].
  Eigen::MatrixXd psf = Eigen::MatrixXd::Zero(n, n);
  const int hx = im.psf_nx / 2, hy = im.psf_ny / 2;
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < n; ++i) {
      const int dx = im.masked_pixels[i] % im.nx - im.masked_pixels[k] % im.nx;
      const int dy = im.masked_pixels[i] / im.nx - im.masked_pixels[k] / im.nx;
      if (std::abs(dx) <= hx && std::abs(dy) <= hy)
        psf(i, k) = im.psf[(hy + dy) * im.psf_nx + (hx + dx)];
    }
  const Eigen::MatrixXd blurred = psf * mapping;
  Eigen::VectorXd weight(n), data(n);
  double normalisation = 0;
  for (int i = 0; i < n; ++i) {
    weight[i] = 1.0 / (im.noise[i] * im.noise[i]);
    data[i] = im.data[i];
    normalisation += std::log(2 * std::numbers::pi * im.noise[i] * im.noise[i]);
  }
  const Eigen::MatrixXd curvature = blurred.transpose() * weight.asDiagonal() * blurred;
  const Eigen::VectorXd data_vector = blurred.transpose() * weight.asDiagonal() * data;

  // H from its definition over directed neighbour pairs (i, j): each adds w_j (s_i - s_j)^2.
  std::vector<double> w(s_count);
  if (reg.kind == Regularisation::Kind::kConstant) {
    for (double& v : w) v = 0.5 * reg.coefficient * reg.coefficient;  // both directions
  } else {
    std::vector<double> signal(s_count, 0.0);
    double maximum = 0;
    for (int j = 0; j < s_count; ++j) {
      double num = 0, den = 0;
      for (int i = 0; i < n; ++i) num += mapping(i, j) * reg.adapt_image[i], den += mapping(i, j);
      signal[j] = den > 0 ? num / den : 0.0;
      maximum = std::max(maximum, signal[j]);
    }
    for (int j = 0; j < s_count; ++j) {
      const double s = std::pow(signal[j] / maximum, reg.signal_scale);
      w[j] = std::pow(reg.inner_coefficient * s + reg.outer_coefficient * (1 - s), 2);
      if (reg.paper_double_square) w[j] *= w[j];
    }
  }
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(s_count, s_count);
  for (int i = 0; i < s_count; ++i)
    for (int k = mesh.neighbour_start()[i]; k < mesh.neighbour_start()[i + 1]; ++k) {
      const int j = mesh.neighbours()[k];
      h(i, i) += w[j], h(j, j) += w[j], h(i, j) -= w[j], h(j, i) -= w[j];
    }
  h.diagonal().array() += problem.settings().regularisation_diagonal;

  const Eigen::MatrixXd system = curvature + h;
  const Eigen::LLT<Eigen::MatrixXd> llt(system);
  const Eigen::VectorXd s = llt.solve(data_vector);
  const Eigen::LLT<Eigen::MatrixXd> llt_h(h);
  DenseReference out;
  out.log_det_system = 2 * llt.matrixLLT().diagonal().array().log().sum();
  out.log_det_reg = 2 * llt_h.matrixLLT().diagonal().array().log().sum();
  out.chi2 = ((data - blurred * s).array().square() * weight.array()).sum();
  out.regularisation_term = s.dot(h * s);
  out.log_evidence = -0.5 * (out.chi2 + out.regularisation_term + out.log_det_system -
                             out.log_det_reg + normalisation);
  return out;
}

// M by brute-force nearest centre (independent of the library's walk).
Eigen::MatrixXd nearest_mapping(const InversionProblem& problem, const testing::Traced& t) {
  const int per = problem.sub_pixels_per_pixel();
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(problem.pixel_count(), t.centres.size());
  for (int k = 0; k < problem.sub_pixel_count(); ++k) {
    int best = 0;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (int j = 0; j < t.centres.size(); ++j) {
      const double d2 = std::pow(t.x[k] - t.centres.x[j], 2) + std::pow(t.y[k] - t.centres.y[j], 2);
      if (d2 < best_d2) best_d2 = d2, best = j;
    }
    m(k / per, best) += 1.0 / per;
  }
  return m;
}

Eigen::MatrixXd to_dense(const SparseRows& rows, int cols) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(rows.rows(), cols);
  for (int i = 0; i < rows.rows(); ++i)
    for (int k = rows.start[i]; k < rows.start[i + 1]; ++k) m(i, rows.index[k]) += rows.value[k];
  return m;
}

void expect_matches(const InversionResult& r, const DenseReference& ref) {
  EXPECT_TRUE(IsClose(r.log_evidence, ref.log_evidence, 1e-8));
  EXPECT_TRUE(IsClose(r.chi2, ref.chi2, 1e-7));
  EXPECT_TRUE(IsClose(r.regularisation_term, ref.regularisation_term, 1e-7));
  EXPECT_TRUE(IsClose(r.log_det_curvature_reg, ref.log_det_system, 1e-9));
  EXPECT_TRUE(IsClose(r.log_det_reg, ref.log_det_reg, 1e-9));
}

TEST(InversionSolve, NearestCellEvidenceEqualsDenseReferenceForEverySolver) {
  SmallProblemSpec spec;
  spec.settings.sub_grid = 2;
  spec.settings.use_border = false;  // relocation is tested on its own
  const Lens lens;
  const Solver solvers[] = {Solver::kTiled, Solver::kDense, Solver::kEigenSimplicial, Solver::kCholmodSimplicial,
                            Solver::kCholmodSupernodal};
  for (Solver solver : solvers) {
    spec.settings.solver = solver;
    const InversionProblem problem = testing::make_problem(spec, lens, 3);
    const testing::Traced t = testing::trace_all(problem, lens);
    const SourceMesh mesh(t.centres.x.data(), t.centres.y.data(), t.centres.size(), 1e-10);
    const auto reg = Regularisation::constant(0.7);
    const InversionResult r = solve(problem, t.x.data(), t.y.data(), t.centres, reg);
    SCOPED_TRACE(static_cast<int>(solver));
    expect_matches(r, dense_reference(problem, nearest_mapping(problem, t), mesh, reg));
  }
}

TEST(InversionSolve, AdaptiveAndDelaunayEvidenceEqualDenseReference) {
  SmallProblemSpec spec;
  spec.settings.sub_grid = 2;
  spec.settings.use_border = false;
  const Lens lens;
  const std::vector<double> adapt =
      adapt_image_with_floor(testing::lensed_image(spec, lens), 0.01);
  for (Interpolation interpolation : {Interpolation::kNearestCell, Interpolation::kDelaunay})
    for (bool paper : {false, true}) {
      spec.settings.interpolation = interpolation;
      const InversionProblem problem = testing::make_problem(spec, lens, 4);
      const testing::Traced t = testing::trace_all(problem, lens);
      const SourceMesh mesh(t.centres.x.data(), t.centres.y.data(), t.centres.size(), 1e-10);
      Regularisation reg = Regularisation::adaptive(2.0, 0.3, 0.6, adapt);
      reg.paper_double_square = paper;
      const InversionResult r = solve(problem, t.x.data(), t.y.data(), t.centres, reg);
      // Delaunay M from the library (its weights are checked in mesh_test.cpp).
      const Eigen::MatrixXd m =
          interpolation == Interpolation::kNearestCell
              ? nearest_mapping(problem, t)
              : to_dense(mapping_operators(problem, t.x.data(), t.y.data(), t.centres).mapping,
                         t.centres.size());
      SCOPED_TRACE(std::to_string(static_cast<int>(interpolation)) + (paper ? " paper" : ""));
      expect_matches(r, dense_reference(problem, m, mesh, reg));
    }
}

// M of the nearest-cell mapping against a brute-force nearest centre per sub-pixel; the
// library adds runs of sub-pixels in one cell at once (count / per), which is exact for
// the 2 x 2 and 4 x 4 sub-grids and equal to rounding for 3 x 3.
TEST(InversionSolve, NearestCellMappingEqualsBruteForceForEachSubGrid) {
  const Lens lens;
  for (int sub_grid : {2, 3, 4}) {
    SmallProblemSpec spec;
    spec.settings.sub_grid = sub_grid;
    spec.settings.use_border = false;  // the brute force maps the raw traced points
    const InversionProblem problem = testing::make_problem(spec, lens);
    const testing::Traced t = testing::trace_all(problem, lens);
    const Eigen::MatrixXd expected = nearest_mapping(problem, t);
    const Eigen::MatrixXd m =
        to_dense(mapping_operators(problem, t.x.data(), t.y.data(), t.centres).mapping, t.centres.size());
    SCOPED_TRACE(sub_grid);
    for (int i = 0; i < m.rows(); ++i)
      for (int j = 0; j < m.cols(); ++j) {
        if (sub_grid != 3) {
          ASSERT_EQ(m(i, j), expected(i, j)) << "pixel " << i << " source " << j;
        }
        ASSERT_TRUE(IsClose(m(i, j), expected(i, j), 1e-15, 1e-16)) << "pixel " << i << " source " << j;
      }
  }
}

// The Delaunay M against one add per sub-pixel of its barycentric weights (from a mesh of
// the caller's centres, whose weights mesh_test.cpp checks); the library sums runs of
// sub-pixels in one triangle first, so the two agree to rounding.
TEST(InversionSolve, DelaunayMappingEqualsThePerSubPixelSum) {
  const Lens lens;
  for (int sub_grid : {2, 3}) {
    SmallProblemSpec spec;
    spec.settings.sub_grid = sub_grid;
    spec.settings.use_border = false;
    spec.settings.interpolation = Interpolation::kDelaunay;
    const InversionProblem problem = testing::make_problem(spec, lens);
    const testing::Traced t = testing::trace_all(problem, lens);
    const SourceMesh mesh(t.centres.x.data(), t.centres.y.data(), t.centres.size(), 1e-10);
    const int per = problem.sub_pixels_per_pixel();
    Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(problem.pixel_count(), t.centres.size());
    int hint = 0;
    for (int k = 0; k < problem.sub_pixel_count(); ++k) {
      const Barycentric b = mesh.interpolate(t.x[k], t.y[k], hint);
      for (int e = 0; e < 3; ++e)
        if (b.vertex[e] >= 0) expected(k / per, b.vertex[e]) += b.weight[e] / per;
    }
    const Eigen::MatrixXd m =
        to_dense(mapping_operators(problem, t.x.data(), t.y.data(), t.centres).mapping, t.centres.size());
    SCOPED_TRACE(sub_grid);
    for (int i = 0; i < m.rows(); ++i)
      for (int j = 0; j < m.cols(); ++j)
        ASSERT_TRUE(IsClose(m(i, j), expected(i, j), 1e-13, 1e-15)) << "pixel " << i << " source " << j;
  }
}

TEST(InversionSolve, BlurredMappingEqualsDirectConvolutionOfEachColumn) {
  SmallProblemSpec spec;
  spec.settings.sub_grid = 2;
  const Lens lens;
  const InversionProblem problem = testing::make_problem(spec, lens);
  const testing::Traced t = testing::trace_all(problem, lens);
  const MappingOperators ops = mapping_operators(problem, t.x.data(), t.y.data(), t.centres);
  const Eigen::MatrixXd m = to_dense(ops.mapping, t.centres.size());
  const Eigen::MatrixXd b = to_dense(ops.blurred, t.centres.size());
  // Every row of M sums to 1 (all light of a pixel goes somewhere).
  for (int i = 0; i < m.rows(); ++i) EXPECT_TRUE(IsClose(m.row(i).sum(), 1.0, 1e-12));
  // Column j of B = direct 2-D convolution of column j of M on the full grid, then masked.
  const ImagePlane& im = problem.image();
  const int h = im.psf_nx / 2;
  for (int j = 0; j < m.cols(); j += 7) {
    std::vector<double> full(im.nx * im.ny, 0.0);
    for (int i = 0; i < m.rows(); ++i) full[im.masked_pixels[i]] = m(i, j);
    for (int i = 0; i < m.rows(); ++i) {
      const int ix = im.masked_pixels[i] % im.nx, iy = im.masked_pixels[i] / im.nx;
      double expected = 0;
      for (int ky = 0; ky < im.psf_ny; ++ky)
        for (int kx = 0; kx < im.psf_nx; ++kx) {
          const int sx = ix - (kx - h), sy = iy - (ky - h);
          if (sx >= 0 && sy >= 0 && sx < im.nx && sy < im.ny)
            expected += im.psf[ky * im.psf_nx + kx] * full[sy * im.nx + sx];
        }
      ASSERT_TRUE(IsClose(b(i, j), expected, 1e-12, 1e-15));
    }
  }
}

// The frame stamping of B = P M on an awkward geometry: an annular mask (rows with two
// runs, source pixels imaged on both sides of the hole), masked pixels listed in a
// scrambled order, and a non-square asymmetric kernel (5 wide, 3 tall) with a zero tap.
// Every column of B against a direct convolution on the full grid, written here.
TEST(InversionSolve, BlurredMappingOnAnAnnulusWithANonSquareKernel) {
  const Lens lens;
  ImagePlane image;
  image.nx = 30;
  image.ny = 26;
  image.pixel_scale = 0.1;
  auto offset = [](int index, int size) { return (index - 0.5 * (size - 1)) * 0.1; };
  for (int flat : circular_mask(image.nx, image.ny, image.pixel_scale, 1.3))
    if (std::hypot(offset(flat % image.nx, image.nx), offset(flat / image.nx, image.ny)) > 0.45)
      image.masked_pixels.push_back(flat);
  std::mt19937_64 rng(11);
  std::shuffle(image.masked_pixels.begin(), image.masked_pixels.end(), rng);
  image.psf_nx = 5;
  image.psf_ny = 3;
  image.psf = {0.01, 0.03, 0.05, 0.02, 0.0, 0.04, 0.12, 0.30, 0.10, 0.03, 0.02, 0.06, 0.15, 0.05, 0.02};
  image.data.assign(image.masked_pixels.size(), 0.0);
  image.noise.assign(image.masked_pixels.size(), 0.1);
  InversionSettings settings;
  settings.sub_grid = 3;
  const InversionProblem problem(image, settings);
  const testing::Traced t = testing::trace_all(problem, lens, 12);
  const MappingOperators ops = mapping_operators(problem, t.x.data(), t.y.data(), t.centres);
  const Eigen::MatrixXd m = to_dense(ops.mapping, t.centres.size());
  const Eigen::MatrixXd b = to_dense(ops.blurred, t.centres.size());
  const ImagePlane& im = problem.image();
  std::vector<int> masked(im.nx * im.ny, -1);
  for (int i = 0; i < problem.pixel_count(); ++i) masked[im.masked_pixels[i]] = i;
  int multiply_covered_rows = 0;  // B columns that span both sides of the hole on one row
  for (int j = 0; j < m.cols(); ++j) {
    std::vector<double> full(im.nx * im.ny, 0.0);
    for (int i = 0; i < m.rows(); ++i) full[im.masked_pixels[i]] = m(i, j);
    double left = 0, right = 0;
    for (int i = 0; i < m.rows(); ++i) {
      const int ix = im.masked_pixels[i] % im.nx, iy = im.masked_pixels[i] / im.nx;
      double expected = 0;
      for (int ky = 0; ky < im.psf_ny; ++ky)
        for (int kx = 0; kx < im.psf_nx; ++kx) {
          const int sx = ix - (kx - 2), sy = iy - (ky - 1);
          if (sx >= 0 && sy >= 0 && sx < im.nx && sy < im.ny && masked[sy * im.nx + sx] >= 0)
            expected += im.psf[ky * im.psf_nx + kx] * full[sy * im.nx + sx];
        }
      ASSERT_TRUE(IsClose(b(i, j), expected, 1e-13, 1e-16)) << "pixel " << i << " column " << j;
      (ix < im.nx / 2 ? left : right) += b(i, j);
    }
    multiply_covered_rows += left > 0 && right > 0;
  }
  EXPECT_GT(multiply_covered_rows, 0);  // the geometry does exercise wide row extents
}

TEST(InversionSolve, NoiselessDataReconstructedToTheNoiseLevel) {
  SmallProblemSpec spec;
  spec.settings.sub_grid = 2;
  spec.settings.interpolation = Interpolation::kDelaunay;
  const Lens lens;
  const InversionProblem problem = testing::make_problem(spec, lens);  // no noise added
  const testing::Traced t = testing::trace_all(problem, lens, 24);
  const InversionResult r = solve(problem, t.x.data(), t.y.data(), t.centres,
                                  Regularisation::constant(0.05));
  double rms = 0, peak = 0;
  for (int i = 0; i < problem.pixel_count(); ++i) {
    const double residual = (problem.image().data[i] - r.model_image[i]) / spec.noise;
    rms += residual * residual;
    peak = std::max(peak, problem.image().data[i]);
  }
  rms = std::sqrt(rms / problem.pixel_count());
  EXPECT_LT(rms, 1.0) << "normalised residual RMS";
  EXPECT_GT(peak / spec.noise, 20.0);  // the test has signal: S/N of the brightest pixel
  EXPECT_TRUE(IsClose(r.chi2, rms * rms * problem.pixel_count(), 1e-10));
  // The source values track the true source at the centres (magnification grid points).
  double max_truth = 0, max_error = 0;
  for (int j = 0; j < t.centres.size(); ++j) {
    const double truth = testing::source_brightness(r.source_centres.x[j], r.source_centres.y[j]);
    max_truth = std::max(max_truth, truth);
  }
  for (int j = 0; j < t.centres.size(); ++j) {
    const double truth = testing::source_brightness(r.source_centres.x[j], r.source_centres.y[j]);
    if (truth > 0.3 * max_truth) max_error = sublens::testing::worst_of(max_error, std::abs(r.source_values[j] - truth));
  }
  EXPECT_LT(max_error, 0.15 * max_truth);
}

TEST(InversionSolve, EvidencePrefersTheTrueLens) {
  SmallProblemSpec spec;
  spec.settings.sub_grid = 2;
  const Lens truth;
  for (Interpolation interpolation : {Interpolation::kNearestCell, Interpolation::kDelaunay}) {
    spec.settings.interpolation = interpolation;
    const InversionProblem problem = testing::make_problem(spec, truth, 11);
    auto evidence = [&](double einstein_radius) {
      Lens lens;
      lens.einstein_radius = einstein_radius;
      const testing::Traced t = testing::trace_all(problem, lens, 16);
      return solve(problem, t.x.data(), t.y.data(), t.centres, Regularisation::constant(0.3))
          .log_evidence;
    };
    const double at_truth = evidence(truth.einstein_radius);
    EXPECT_GT(at_truth, evidence(truth.einstein_radius * 1.05) + 10);
    EXPECT_GT(at_truth, evidence(truth.einstein_radius * 0.95) + 10);
  }
}

// ln Z along a fine scan of the Einstein radius (step 2e-4"), everything else fixed.
// With the source-plane centres held fixed, barycentric weights make ln Z smooth while the
// nearest-cell mapping jumps as sub-pixels cross cell boundaries (the paper's "patchy"
// posteriors). With the centres re-traced at every step (the magnification mesh moves with
// the lens), Delaunay edge flips still change H and the interpolation discontinuously, so
// Delaunay is only about twice as smooth there.
TEST(InversionSolve, DelaunayScanIsSmootherThanNearestCell) {
  SmallProblemSpec spec;
  spec.settings.sub_grid = 2;
  const Lens truth;
  double roughness[2][2];  // [centres re-traced][interpolation]
  for (int moving = 0; moving < 2; ++moving)
    for (int mode = 0; mode < 2; ++mode) {
      spec.settings.interpolation = mode ? Interpolation::kDelaunay : Interpolation::kNearestCell;
      const InversionProblem problem = testing::make_problem(spec, truth, 5);
      const Points fixed_centres = testing::trace_all(problem, truth, 16).centres;
      std::vector<double> scan;
      for (int k = 0; k < 21; ++k) {
        Lens lens;
        lens.einstein_radius = 0.798 + 0.0002 * k;
        testing::Traced t = testing::trace_all(problem, lens, 16);
        if (!moving) t.centres = fixed_centres;
        scan.push_back(solve(problem, t.x.data(), t.y.data(), t.centres,
                             Regularisation::constant(0.3)).log_evidence);
      }
      roughness[moving][mode] = scan_roughness(scan);
    }
  RecordProperty("roughness_fixed_nearest", std::to_string(roughness[0][0]));
  RecordProperty("roughness_fixed_delaunay", std::to_string(roughness[0][1]));
  RecordProperty("roughness_moving_nearest", std::to_string(roughness[1][0]));
  RecordProperty("roughness_moving_delaunay", std::to_string(roughness[1][1]));
  EXPECT_LT(roughness[0][1], 0.2 * roughness[0][0])
      << "fixed centres: nearest " << roughness[0][0] << " delaunay " << roughness[0][1];
  EXPECT_LT(roughness[0][1], 0.2) << "a smooth scan has second differences << 1 nat";
  EXPECT_GT(roughness[0][0], 0.5) << "the nearest-cell scan is patchy";
  EXPECT_LT(roughness[1][1], roughness[1][0])
      << "moving centres: nearest " << roughness[1][0] << " delaunay " << roughness[1][1];
}

TEST(InversionSolve, ConcurrentEvaluationsMatchSequentialOnes) {
  SmallProblemSpec spec;
  spec.settings.sub_grid = 2;
  spec.settings.solver = Solver::kEigenSimplicial;
  const Lens truth;
  const InversionProblem problem = testing::make_problem(spec, truth, 2);
  auto run = [&](double einstein_radius, InversionWorkspace* workspace) {
    Lens lens;
    lens.einstein_radius = einstein_radius;
    const testing::Traced t = testing::trace_all(problem, lens);
    return solve(problem, t.x.data(), t.y.data(), t.centres, Regularisation::constant(0.5),
                 workspace)
        .log_evidence;
  };
  const double a = run(0.78, nullptr), b = run(0.82, nullptr);
  double ta[6], tb[6];
  std::thread first([&] {
    InversionWorkspace w;
    for (double& v : ta) v = run(0.78, &w);
  });
  std::thread second([&] {
    InversionWorkspace w;
    for (double& v : tb) v = run(0.82, &w);
  });
  first.join();
  second.join();
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(ta[k], a);
    EXPECT_EQ(tb[k], b);
  }
}

TEST(InversionSolve, SymbolicAnalysisIsReusedWhenThePatternRepeats) {
  SmallProblemSpec spec;
  spec.settings.sub_grid = 2;
  spec.settings.solver = Solver::kCholmodSimplicial;
  const Lens lens;
  const InversionProblem problem = testing::make_problem(spec, lens, 2);
  const testing::Traced t = testing::trace_all(problem, lens);
  InversionWorkspace w;
  const auto r1 = solve(problem, t.x.data(), t.y.data(), t.centres, Regularisation::constant(0.5), &w);
  const auto r2 = solve(problem, t.x.data(), t.y.data(), t.centres, Regularisation::constant(2.0), &w);
  const auto fresh = solve(problem, t.x.data(), t.y.data(), t.centres, Regularisation::constant(2.0));
  EXPECT_EQ(r1.symbolic_analyses, 1);
  EXPECT_EQ(r2.symbolic_analyses, 0);
  EXPECT_TRUE(IsClose(r2.log_evidence, fresh.log_evidence, 1e-12));
}

// A mass-fixed search repeats one tracing with new regularisation coefficients: from the
// third such call on a workspace, steps 1-5 are reused, with the fresh evaluation's numbers
// bit for bit; a changed tracing (or the setting off) recomputes them.
TEST(InversionSolve, StepsOneToFiveAreReusedWhenTheTracingRepeats) {
  SmallProblemSpec spec;
  spec.settings.sub_grid = 2;
  const Lens lens;
  const InversionProblem problem = testing::make_problem(spec, lens, 2);
  const testing::Traced t = testing::trace_all(problem, lens);
  InversionWorkspace w;
  std::vector<InversionResult> results;
  for (double lambda : {0.5, 2.0, 3.0, 0.7}) {
    results.push_back(solve(problem, t.x.data(), t.y.data(), t.centres, Regularisation::constant(lambda), &w));
    const auto fresh = solve(problem, t.x.data(), t.y.data(), t.centres, Regularisation::constant(lambda));
    EXPECT_EQ(results.back().log_evidence, fresh.log_evidence);
    EXPECT_EQ(results.back().model_image, fresh.model_image);
    EXPECT_EQ(results.back().source_values, fresh.source_values);
    EXPECT_EQ(results.back().source_centres.x, fresh.source_centres.x);
  }
  EXPECT_FALSE(results[0].reused_tracing);
  EXPECT_FALSE(results[1].reused_tracing);
  EXPECT_TRUE(results[2].reused_tracing);
  EXPECT_TRUE(results[3].reused_tracing);

  std::vector<double> moved_x = t.x;
  moved_x[moved_x.size() / 2] += 1e-9;
  const auto moved = solve(problem, moved_x.data(), t.y.data(), t.centres, Regularisation::constant(3.0), &w);
  const auto moved_fresh = solve(problem, moved_x.data(), t.y.data(), t.centres, Regularisation::constant(3.0));
  EXPECT_FALSE(moved.reused_tracing);
  EXPECT_EQ(moved.log_evidence, moved_fresh.log_evidence);
  const auto back = solve(problem, t.x.data(), t.y.data(), t.centres, Regularisation::constant(3.0), &w);
  EXPECT_FALSE(back.reused_tracing);
  EXPECT_EQ(back.log_evidence, results[2].log_evidence);

  spec.settings.reuse_unchanged_tracing = false;
  const InversionProblem off = testing::make_problem(spec, lens, 2);
  InversionWorkspace w_off;
  for (int k = 0; k < 3; ++k)
    EXPECT_FALSE(solve(off, t.x.data(), t.y.data(), t.centres, Regularisation::constant(2.0), &w_off).reused_tracing);
}

// For lambda^2 >> eps the direct Cholesky of H loses the constant direction's pivot; the
// grounded-Laplacian route must continue the exact scaling ln det(lambda^2 L + eps I) =
// ln eps + (n - 1) ln lambda^2 + const (to O(eps / lambda^2 mu_2)).
TEST(InversionSolve, LogDetRegularisationStaysExactForLargeCoefficients) {
  SmallProblemSpec spec;
  spec.settings.sub_grid = 2;
  spec.settings.uniform_solution_tolerance = 0;  // very smooth solutions are fine here
  const Lens lens;
  const InversionProblem problem = testing::make_problem(spec, lens, 3);
  const testing::Traced t = testing::trace_all(problem, lens, 16);
  auto log_det_reg = [&](double lambda) {
    return solve(problem, t.x.data(), t.y.data(), t.centres, Regularisation::constant(lambda))
        .log_det_reg;
  };
  const int n = t.centres.size();
  const double step = 2.0 * (n - 1) * std::log(10.0);
  // Straddles the switch from the direct Cholesky (lambda^2 < 1e10 eps = 100) to the identity.
  const double at_tenth = log_det_reg(0.1);
  EXPECT_TRUE(IsClose(log_det_reg(10.0) - at_tenth, 2 * step, 1e-6));
  EXPECT_TRUE(IsClose(log_det_reg(1e3) - at_tenth, 4 * step, 1e-6));
  EXPECT_TRUE(IsClose(log_det_reg(1e6) - at_tenth, 7 * step, 1e-6));
}

// ---- degenerate inputs ----

class InversionReject : public ::testing::Test {
 protected:
  void SetUp() override { spec_.settings.sub_grid = 2; }
  InversionProblem problem() const { return testing::make_problem(spec_, lens_, 1); }
  SmallProblemSpec spec_;
  Lens lens_;
};

template <class F>
void expect_numerical_error(F&& f, const std::string& fragment) {
  try {
    f();
    ADD_FAILURE() << "no error thrown; expected one mentioning '" << fragment << "'";
  } catch (const core::NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST_F(InversionReject, FewerThanThreeSourcePixels) {
  const InversionProblem p = problem();
  testing::Traced t = testing::trace_all(p, lens_);
  t.centres.x.resize(2);
  t.centres.y.resize(2);
  expect_numerical_error([&] { solve(p, t.x.data(), t.y.data(), t.centres, Regularisation::constant(1)); },
                         "too few source pixels");
}

TEST_F(InversionReject, CoincidentAndCollinearCentres) {
  spec_.settings.use_border = false;
  const InversionProblem p = problem();
  testing::Traced t = testing::trace_all(p, lens_);
  t.centres.x[5] = t.centres.x[9];
  t.centres.y[5] = t.centres.y[9];
  expect_numerical_error([&] { solve(p, t.x.data(), t.y.data(), t.centres, Regularisation::constant(1)); },
                         "coincident");
  t.centres.x[5] += 1e-13;  // not identical, but closer than the tolerance
  try {
    solve(p, t.x.data(), t.y.data(), t.centres, Regularisation::constant(1));
    ADD_FAILURE() << "near-coincident centres accepted";
  } catch (const core::NumericalError& e) {
    const std::string message = e.what();  // names the caller's indices
    EXPECT_TRUE(message.find("centres 5 and 9 coincide") != std::string::npos ||
                message.find("centres 9 and 5 coincide") != std::string::npos) << message;
  }
  Points line;
  for (int k = 0; k < 5; ++k) line.x.push_back(0.1 * k), line.y.push_back(0.2 * k);
  expect_numerical_error([&] { solve(p, t.x.data(), t.y.data(), line, Regularisation::constant(1)); },
                         "collinear");
}

TEST_F(InversionReject, NonFiniteTracedPositions) {
  const InversionProblem p = problem();
  testing::Traced t = testing::trace_all(p, lens_);
  t.x[17] = std::numeric_limits<double>::quiet_NaN();
  expect_numerical_error([&] { solve(p, t.x.data(), t.y.data(), t.centres, Regularisation::constant(1)); },
                         "not finite");
}

TEST_F(InversionReject, SingularRegularisationAndNonPositiveDefiniteSystem) {
  spec_.settings.regularisation_diagonal = 0;
  spec_.settings.use_border = false;
  const InversionProblem p = problem();
  testing::Traced t = testing::trace_all(p, lens_);
  // lambda = 0 and no diagonal: H = 0. A centre far from every traced sub-pixel receives no
  // light, so F + H has an empty row too.
  t.centres.x.push_back(50.0);
  t.centres.y.push_back(50.0);
  expect_numerical_error([&] { solve(p, t.x.data(), t.y.data(), t.centres, Regularisation::constant(0)); },
                         "F + H is not positive definite");
  // With some regularisation F + H is fine but H without its diagonal is a singular Laplacian.
  try {
    const auto r = solve(p, t.x.data(), t.y.data(), t.centres, Regularisation::constant(1));
    ADD_FAILURE() << "singular H accepted, ln det H = " << r.log_det_reg;
  } catch (const core::NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("regularisation matrix H"), std::string::npos) << e.what();
  }
}

TEST_F(InversionReject, UniformSolutionAndBadCoefficients) {
  ImagePlane image = testing::empty_image(spec_);  // data all zero -> s = 0
  const InversionProblem p(image, spec_.settings);
  const testing::Traced t = testing::trace_all(p, lens_);
  expect_numerical_error([&] { solve(p, t.x.data(), t.y.data(), t.centres, Regularisation::constant(1)); },
                         "degenerate solution");
  const InversionProblem q = problem();
  EXPECT_THROW(solve(q, t.x.data(), t.y.data(), t.centres, Regularisation::constant(-1)),
               core::InputError);
  EXPECT_THROW(solve(q, t.x.data(), t.y.data(), t.centres,
                     Regularisation::adaptive(1, 1, 1, std::span<const double>())),
               core::InputError);
}

TEST(InversionProblemTest, RejectsMalformedImagePlanes) {
  SmallProblemSpec spec;
  ImagePlane good = testing::empty_image(spec);
  EXPECT_NO_THROW(InversionProblem(good, spec.settings));
  ImagePlane bad = good;
  bad.noise[3] = 0;
  EXPECT_THROW(InversionProblem(bad, spec.settings), core::InputError);
  bad = good;
  bad.psf_nx = 4;
  EXPECT_THROW(InversionProblem(bad, spec.settings), core::InputError);
  bad = good;
  bad.data.pop_back();
  EXPECT_THROW(InversionProblem(bad, spec.settings), core::InputError);
  bad = good;
  bad.masked_pixels[1] = bad.masked_pixels[0];
  EXPECT_THROW(InversionProblem(bad, spec.settings), core::InputError);
  try {
    bad = good;
    bad.noise[3] = -1;
    InversionProblem p(bad, spec.settings);
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("noise[3]"), std::string::npos) << e.what();
  }
}

TEST(InversionProblemTest, NoiseNormalisationAndEdgePixels) {
  SmallProblemSpec spec;
  const ImagePlane image = testing::empty_image(spec);
  const InversionProblem p(image, spec.settings);
  EXPECT_TRUE(IsClose(p.noise_normalisation(),
                      p.pixel_count() * std::log(2 * std::numbers::pi * spec.noise * spec.noise),
                      1e-12));
  // Edge pixels of a disc: inside the mask, with a neighbour outside; all lie near the rim.
  for (int i : p.edge_pixels()) {
    const double r = std::hypot(p.pixel_x()[i], p.pixel_y()[i]);
    EXPECT_GT(r, spec.mask_radius - 1.5 * std::sqrt(2.0) * spec.scale);
  }
  EXPECT_GT(p.edge_pixels().size(), 2 * std::numbers::pi * spec.mask_radius / spec.scale * 0.8);
}

}  // namespace
}  // namespace sublens::inversion
