#include "inversion/solve.hpp"

// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 GEBP kernel (the
// dense LLT's blocked update), an intrinsic-header artefact, not our code; CI uses -Werror.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

#include <algorithm>
#include <array>
#include <ctime>
#include <cmath>
#include <string>

#include <Eigen/CholmodSupport>
#include <Eigen/Dense>
#include <Eigen/SparseCholesky>

#include "core/error.hpp"
#include "inversion/border.hpp"
#include "inversion/tiled_cholesky.hpp"

namespace sublens::inversion {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

struct InversionWorkspace::Impl {
  std::vector<double> sub_x, sub_y;        // relocated traced sub-pixels
  std::vector<int> order;                  // internal source index -> caller's index
  std::vector<int> slot;                   // sized to the source pixel count
  std::vector<double> source_sum;          // per source pixel: the current M row's sum
  std::vector<int> source_stamp, source_touched;
  SparseRows mapping_columns;              // M transposed (rows = source pixels)
  std::vector<double> frame;               // PSF stamping frame (problem.psf_frame())
  std::vector<int> row_min, row_max;       // per frame row: the current column's x extent
  SparseRows blurred_columns;              // B transposed (entries: start.back())
  std::vector<int> hint;                   // per masked pixel: last mesh vertex / triangle
  SparseRows mapping, blurred;
  Eigen::MatrixXd curvature;               // dense lower triangle of F (+ H)
  Eigen::VectorXd data_vector;
  SparseMatrix system, reg;                // sparse F + H and H (lower triangles)
  Eigen::SimplicialLLT<SparseMatrix, Eigen::Lower, Eigen::AMDOrdering<int>> eigen_llt, reg_llt;
  Eigen::CholmodSimplicialLLT<SparseMatrix, Eigen::Lower> cholmod_simplicial;
  Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower> cholmod_supernodal;
  std::vector<int> system_pattern_outer, system_pattern_inner;  // pattern of the last analysis
  std::vector<int> reg_pattern_outer, reg_pattern_inner;
  int system_solver = -1;
  // The last call's inputs and, once two calls in a row had the same inputs, what steps
  // 1-5 made of them (solve.hpp: a search with the mass fixed repeats the same tracing).
  std::vector<int> moved;                  // sub-pixels the border relocation moved
  std::vector<double> moved_x, moved_y;    // their traced positions
  std::vector<double> input_cx, input_cy;  // the last call's traced centres
  bool inputs_valid = false, prepared_valid = false;
  std::unique_ptr<SourceMesh> prepared_mesh;
  Points prepared_centres;
  Eigen::MatrixXd prepared_curvature;  // lower triangle of F (without H)
  Eigen::VectorXd prepared_data_vector;
};

InversionWorkspace::InversionWorkspace() : impl_(std::make_unique<Impl>()) {}
InversionWorkspace::~InversionWorkspace() = default;

namespace {

// Stage times are this thread's CPU time: the machine is shared (2 cores, many processes),
// where wall time measures the scheduler, not the code.
struct Clock {
  using time_point = double;  // ms
  static time_point now() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
  }
};
double elapsed_ms(Clock::time_point& since) {
  const double now = Clock::now();
  const double ms = now - since;
  since = now;
  return ms;
}

// Accumulates one sparse row into a dense per-column buffer with a branch-free "first seen"
// list (a stamp per column records the last row that touched it), then appends it.
struct RowAccumulator {
  double* sum;
  int* stamp;
  int* touched;  // capacity: columns + 1
  int count = 0;
  int row = 0;
  void add(int j, double v) {
    sum[j] += v;
    touched[count] = j;
    count += stamp[j] != row;
    stamp[j] = row;
  }
  void end_row(SparseRows& rows) {
    for (int c = 0; c < count; ++c) {
      const int j = touched[c];
      rows.index.push_back(j);
      rows.value.push_back(sum[j]);
      sum[j] = 0.0;
    }
    rows.start.push_back(static_cast<int>(rows.index.size()));
    count = 0;
    ++row;
  }
};

void check_finite(const double* x, const double* y, int count, const char* what) {
  for (int i = 0; i < count; ++i)
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
      throw core::NumericalError(std::string("inversion: traced ") + what + " " +
                                 std::to_string(i) + " is not finite; got (" +
                                 core::to_string_exact(x[i]) + ", " +
                                 core::to_string_exact(y[i]) + "); expected finite positions");
}

void build_mapping(const InversionProblem& problem, const double* sx, const double* sy,
                   const SourceMesh& mesh, InversionWorkspace::Impl& w) {
  const int n = problem.pixel_count(), per = problem.sub_pixels_per_pixel();
  const double weight = 1.0 / per;
  SparseRows& m = w.mapping;
  m.start.assign(1, 0);
  m.index.clear();
  m.value.clear();
  const int s_count = mesh.size();
  w.source_sum.assign(s_count, 0.0);
  w.source_stamp.assign(s_count, -1);
  w.source_touched.resize(s_count + 1);
  RowAccumulator acc{w.source_sum.data(), w.source_stamp.data(), w.source_touched.data()};
  if (problem.settings().interpolation == Interpolation::kNearestCell) {
    // Walking from the previous sub-pixel's cell usually ends in one step. A lookup grid
    // over the source plane (cells inside one Voronoi cell answered by a load, 8 or 32 cells
    // per source pixel) was measured slower: 3.1-3.2 ms against 2.2 (issue 7 item 6).
    // Consecutive sub-pixels mostly share a cell: a run of them is counted in a register
    // and added once, count / per (the same sum as one add per sub-pixel when per is a
    // power of 2, as the 4 x 4 sub-grid; to rounding otherwise), instead of a chain of
    // read-modify-writes through the accumulator's memory (bench likelihood, CPU minima of
    // 30 calls: 1.86-1.97 ms against 2.18-2.23; issue 7 item 6).
    // Measured and not faster (2026-12-22): testing a whole image pixel's 16 sub-pixels at
    // once against the previous cell's bisectors (8-lane, with a rounding margin that keeps
    // the walk's answer) and skipping the walks when all are inside. 37% of the pixels pass,
    // yet mapping went 1.62-1.65 -> 1.59-1.62 ms: a walk that stays in its cell is cheap.
    int v = 0;
    for (int i = 0; i < n; ++i) {
      int run_cell = -1, run = 0;
      for (int k = i * per; k < (i + 1) * per; ++k) {
        v = mesh.nearest(sx[k], sy[k], v);
        if (v != run_cell) {
          if (run) acc.add(run_cell, run * weight);
          run_cell = v, run = 0;
        }
        ++run;
      }
      acc.add(run_cell, run * weight);
      acc.end_row(m);
    }
  } else {
    // As above, a run of sub-pixels with the same vertices sums its weights in registers
    // and adds them once (equal to rounding to one add per sub-pixel): bench likelihood,
    // 3 interleaved rounds, Delaunay mapping CPU minima 5.9-6.0 ms against 6.7-6.9.
    int t = mesh.triangle_of_vertex(0);
    for (int i = 0; i < n; ++i) {
      std::array<int, 3> run_vertex{-1, -1, -1};
      std::array<double, 3> run_weight{0, 0, 0};
      auto flush = [&] {
        for (int e = 0; e < 3; ++e)
          if (run_vertex[e] >= 0 && run_weight[e] > 0) acc.add(run_vertex[e], run_weight[e]);
      };
      for (int k = i * per; k < (i + 1) * per; ++k) {
        const Barycentric b = mesh.interpolate(sx[k], sy[k], t);
        if (b.vertex != run_vertex) {
          flush();
          run_vertex = b.vertex;
          run_weight = {0, 0, 0};
        }
        for (int e = 0; e < 3; ++e)
          if (b.weight[e] > 0) run_weight[e] += weight * b.weight[e];
      }
      flush();
      acc.end_row(m);
    }
  }
}

// Rows of a transposed (a has a.start.back() entries). Entries of each output row come
// out in ascending column order.
void transpose(const SparseRows& a, int columns, SparseRows& out) {
  const std::size_t nnz = a.start.back();  // a.index/value may be longer
  out.start.assign(columns + 1, 0);
  for (std::size_t k = 0; k < nnz; ++k) ++out.start[a.index[k] + 1];
  for (int j = 0; j < columns; ++j) out.start[j + 1] += out.start[j];
  out.index.resize(nnz);
  out.value.resize(nnz);
  std::vector<int> fill(out.start.begin(), out.start.end() - 1);
  for (int i = 0; i < a.rows(); ++i)
    for (int k = a.start[i]; k < a.start[i + 1]; ++k) {
      const int slot = fill[a.index[k]]++;
      out.index[slot] = i;
      out.value[slot] = a.value[k];
    }
}

// B = P M, one source pixel (column) at a time: each entry (k, w) of M[:, j] stamps w K
// onto a dense zero frame (problem.psf_frame(): one unit-stride axpy per kernel row, no
// index lists), then the frame cells the stamps reached are read back, masked ones
// appended to B[:, j], and zeroed. Each B[i, j] sums the products w K in ascending k, as
// the earlier index-list scatter did, so B is unchanged bit for bit (exact zeros are not
// stored).
// The read-back covers, per frame row, the span of the stamps that reach it (per-row
// extents of the column's pixels, grown by the kernel half-width).
// B's rows, needed for F, come from a transpose with sorted columns.
// Measured and not faster (issue 7 item 6; bench likelihood, 9 x 9 Gaussian PSF, CPU minima
// of 30 calls): the separable kernel as an x pass of 9 taps per M entry then an 8-lane
// y pass (2.37 ms against 2.40: of it, M's transpose 0.14, stamps + read-back 1.55, B's
// transpose 1.2, so the 81-tap stamps are not the cost); B made row by row from the two
// 1-D passes through a dense accumulator (3.4 ms: chains of read-modify-writes on the
// accumulator's slots); the transpose through 128-row buckets (2.97 against 2.57).
void build_blurred(const InversionProblem& problem, InversionWorkspace::Impl& w) {
  const InversionProblem::PsfFrame& frame = problem.psf_frame();
  const ImagePlane& im = problem.image();
  const int n = problem.pixel_count();
  const int s_count = static_cast<int>(w.slot.size());
  transpose(w.mapping, s_count, w.mapping_columns);
  const SparseRows& m = w.mapping_columns;
  SparseRows& bc = w.blurred_columns;
  const int stride = frame.nx, kx = im.psf_nx, ky = im.psf_ny, hx = kx / 2, hy = ky / 2;
  // The frame is all zero between calls (the read-back zeroes every cell a stamp reached),
  // so it is cleared only when first made or resized.
  if (w.frame.size() != static_cast<std::size_t>(frame.nx) * frame.ny)
    w.frame.assign(static_cast<std::size_t>(frame.nx) * frame.ny, 0.0);
  w.row_min.assign(frame.ny, frame.nx);
  w.row_max.assign(frame.ny, -1);
  double* f = w.frame.data();
  int* row_min = w.row_min.data();
  int* row_max = w.row_max.data();
  const double* kernel = im.psf.data();
  const int* to_masked = frame.frame_to_masked.data();
  bc.start.assign(1, 0);
  int count = 0;  // entries of B so far; bc.index/value are grown ahead of it
  for (int j = 0; j < s_count; ++j) {
    int y_lo = frame.ny, y_hi = -1;
    for (int r = m.start[j]; r < m.start[j + 1]; ++r) {
      const int k = m.index[r];
      const double weight = m.value[r];
      const int fx = frame.frame_x[k], fy = frame.frame_y[k];
      double* corner = f + frame.position[k] - hy * stride - hx;
      // Scalar on purpose: consecutive stamps overlap, and vector stores followed by
      // overlapping misaligned vector loads defeat store-to-load forwarding (measured 1.8
      // against 1.2 ms with 8-wide padded rows).
      for (int a = 0; a < ky; ++a) {
        double* row = corner + a * stride;
        const double* krow = kernel + a * kx;
        for (int b = 0; b < kx; ++b) row[b] += weight * krow[b];
      }
      row_min[fy] = std::min(row_min[fy], fx);
      row_max[fy] = std::max(row_max[fy], fx);
      y_lo = std::min(y_lo, fy);
      y_hi = std::max(y_hi, fy);
    }
    for (int y = y_lo - hy; y <= y_hi + hy; ++y) {
      int x_lo = frame.nx, x_hi = -1;
      for (int source = std::max(y_lo, y - hy); source <= std::min(y_hi, y + hy); ++source) {
        x_lo = std::min(x_lo, row_min[source]);
        x_hi = std::max(x_hi, row_max[source]);
      }
      if (x_hi < 0) continue;
      double* row = f + static_cast<std::size_t>(y) * stride;
      const int* masked = to_masked + static_cast<std::size_t>(y) * stride;
      const int x0 = x_lo - hx, x1 = x_hi + hx;
      if (bc.index.size() < static_cast<std::size_t>(count + x1 - x0 + 1)) {
        bc.index.resize(2 * (count + x1 - x0 + 1));
        bc.value.resize(bc.index.size());
      }
      int* out_index = bc.index.data();
      double* out_value = bc.value.data();
      // Branch-free append: every cell is written, kept only when masked and non-zero.
      for (int x = x0; x <= x1; ++x) {
        const double v = row[x];
        out_index[count] = masked[x];
        out_value[count] = v;
        count += (v != 0.0) & (masked[x] >= 0);
        row[x] = 0.0;
      }
    }
    for (int y = y_lo; y <= y_hi; ++y) row_min[y] = frame.nx, row_max[y] = -1;
    bc.start.push_back(count);
  }
  // bc.index/value keep their (grown) size across calls; bc.start.back() is the count.
  transpose(bc, n, w.blurred);
}

// Prepares workspace buffers and runs steps 1-4; returns the mesh.
SourceMesh prepare(const InversionProblem& problem, const double* traced_x, const double* traced_y,
                   const Points& centres, InversionWorkspace::Impl& w, Points& relocated,
                   StageTimes& times) {
  auto clock = Clock::now();
  const int nsub = problem.sub_pixel_count();
  const int count = centres.size();
  if (static_cast<int>(centres.y.size()) != count)
    throw core::InputError(core::Location{"inversion", "centres"},
                           "source centres need as many y as x coordinates",
                           std::to_string(centres.y.size()), std::to_string(count));
  if (count < 3)
    throw core::NumericalError("inversion: too few source pixels; got " + std::to_string(count) +
                               "; expected at least 3");
  check_finite(traced_x, traced_y, nsub, "sub-pixel");
  check_finite(centres.x.data(), centres.y.data(), count, "source pixel centre");
  w.sub_x.assign(traced_x, traced_x + nsub);
  w.sub_y.assign(traced_y, traced_y + nsub);
  relocated = centres;
  w.moved.clear();
  w.moved_x.clear();
  w.moved_y.clear();
  if (problem.settings().use_border) {
    const BorderRelocator border(problem, traced_x, traced_y);
    // The moved sub-pixels' traced positions are kept: with w.sub_x/y they give back the
    // traced input, which solve() compares with the next call's.
    border.relocate(w.sub_x.data(), w.sub_y.data(), nsub, &w.moved);
    w.moved_x.resize(w.moved.size());
    w.moved_y.resize(w.moved.size());
    for (std::size_t m = 0; m < w.moved.size(); ++m) {
      w.moved_x[m] = traced_x[w.moved[m]];
      w.moved_y[m] = traced_y[w.moved[m]];
    }
    border.relocate(relocated.x.data(), relocated.y.data(), count);
  }
  times.relocation = elapsed_ms(clock);
  // Internally the source pixels are numbered by distance from their centroid, so that the
  // Cholesky factor of F + H keeps many off-diagonal tiles zero (measured on the bench
  // problem: 57% of 64-wide tiles non-zero against 66% for a sweep in y, 65% for reverse
  // Cuthill-McKee and 100% for AMD; factorisation 3.2 ms against 4.8, 4.5 and 9.4).
  // Fill-reducing orderings of F + H's own graph do not help the tiles either (bench SIS
  // problem, 32-wide tiles, 2026-12-14): AMD 442 of 528 tiles non-zero (6.4 ms), METIS 447
  // (6.4 ms), CHOLMOD's NESDIS 340 (3.9 ms), against 279 (2.5 ms) for this ordering. F's
  // couplings reach far along the mesh (18% of its non-zeros join centres 12 or more
  // Delaunay hops apart: image pixels whose PSF footprint straddles distant source regions),
  // so nested dissection's separators are wide.
  double mean_x = 0, mean_y = 0;
  for (int j = 0; j < count; ++j) mean_x += relocated.x[j], mean_y += relocated.y[j];
  mean_x /= count;
  mean_y /= count;
  std::vector<double> radius2(count);
  for (int j = 0; j < count; ++j)
    radius2[j] = (relocated.x[j] - mean_x) * (relocated.x[j] - mean_x) +
                 (relocated.y[j] - mean_y) * (relocated.y[j] - mean_y);
  w.order.resize(count);
  for (int j = 0; j < count; ++j) w.order[j] = j;
  std::sort(w.order.begin(), w.order.end(), [&](int a, int b) {
    return radius2[a] != radius2[b] ? radius2[a] < radius2[b] : a < b;
  });
  Points sorted;
  sorted.x.resize(count);
  sorted.y.resize(count);
  for (int j = 0; j < count; ++j) {
    sorted.x[j] = relocated.x[w.order[j]];
    sorted.y[j] = relocated.y[w.order[j]];
  }
  SourceMesh mesh(sorted.x.data(), sorted.y.data(), count,
                  problem.settings().coincident_tolerance, w.order.data());
  times.mesh = elapsed_ms(clock);
  w.slot.assign(count, -1);
  build_mapping(problem, w.sub_x.data(), w.sub_y.data(), mesh, w);
  times.mapping = elapsed_ms(clock);
  build_blurred(problem, w);
  times.blurring = elapsed_ms(clock);
  return mesh;
}

// Step 5: D and the lower triangle of F (into w.data_vector, w.curvature) from w.blurred.
void add_curvature(const InversionProblem& problem, InversionWorkspace::Impl& w) {
  const int s_count = static_cast<int>(w.order.size());
  const int n = problem.pixel_count();
  const auto& inverse_variance = problem.inverse_variance();
  const auto& data = problem.image().data;
  const SparseRows& b = w.blurred;
  // D and the lower triangle of F by rank-1 row updates (hotpaths.md: 3x faster than a
  // sparse B^T W B product). Measured and not faster (issue 7 item 6): fusing the blurring
  // into this step by 4 x 4 image-pixel blocks (each block's 16-row slab of B built densely
  // from M and 16-lane PSF weight vectors, its Gram matrix accumulated in AVX-512 registers
  // and added to F once per block: 4.5 ms for blurring + curvature against 4.6, because the
  // ~22 source pixels reaching a block give ~400 scattered F updates per 16 pixels, and the
  // model image then needs a separate P (M s), +0.4 ms); summing each 8 x 8 (or 4 x 4) image
  // tile's row updates into a dense Gram matrix over its source pixels, then adding that
  // into F (curvature 5.0 ms against 2.6; 4 x 4: 8.7 against 3.5 on a loaded machine).
  // Nor (2026-12-23, bench likelihood, 3 interleaved rounds): clearing only the previous
  // factor's non-zero tiles and handing the tiled Cholesky F + H's tiles from B's and H's
  // patterns instead of its scan (bit for bit the same ln Z): the factorisation went
  // 2.78-2.86 -> 2.62-2.73 ms and clearing the flagged tiles took 0.06-0.12 ms, but the
  // per-row tile pass cost 0.85 ms (0.48 branch-free), so the call went 12.8-13.2 -> 13.6-14.2.
  // Nor (2026-12-24, bench likelihood, eBPL, 2 interleaved rounds): the masked pixels in Morton
  // (Z-curve) order rather than raster order, so that consecutive rows of B touch nearby
  // columns of F: curvature 1.94-2.06 ms against 1.92-1.93, mapping and blurring no faster.
  w.curvature.resize(s_count, s_count);
  for (int c = 0; c < s_count; ++c)
    std::fill(w.curvature.data() + static_cast<std::size_t>(c) * s_count + c,
              w.curvature.data() + static_cast<std::size_t>(c + 1) * s_count, 0.0);
  w.data_vector.setZero(s_count);
  double* f = w.curvature.data();
  for (int i = 0; i < n; ++i) {
    const int begin = b.start[i], end = b.start[i + 1];
    const double wi = inverse_variance[i];
    const double wd = wi * data[i];
    // Row entries are sorted, so q >= p gives rows >= jp in column jp. Four columns per pass
    // (then two, then one) share the loads of (index, value) and quarter the loop exits
    // (mispredicted, as the trip count shrinks each time); each F entry still gets one product
    // per row, in the same order of i, so F is the same bit for bit. Bench likelihood (eBPL,
    // 3 interleaved rounds, 2026-12-24): curvature 1.50-1.51 ms against 1.73-1.74 for two
    // columns a pass; eight a pass was slower (2.16-2.19: the eight columns' pointers spill).
    int p = begin;
    for (; p + 3 < end; p += 4) {
      const int j0 = b.index[p], j1 = b.index[p + 1], j2 = b.index[p + 2], j3 = b.index[p + 3];
      const double b0 = b.value[p], b1 = b.value[p + 1], b2 = b.value[p + 2], b3 = b.value[p + 3];
      w.data_vector[j0] += wd * b0;
      w.data_vector[j1] += wd * b1;
      w.data_vector[j2] += wd * b2;
      w.data_vector[j3] += wd * b3;
      const double w0 = wi * b0, w1 = wi * b1, w2 = wi * b2, w3 = wi * b3;
      double* c0 = f + static_cast<std::size_t>(j0) * s_count;
      double* c1 = f + static_cast<std::size_t>(j1) * s_count;
      double* c2 = f + static_cast<std::size_t>(j2) * s_count;
      double* c3 = f + static_cast<std::size_t>(j3) * s_count;
      c0[j0] += w0 * b0;
      c0[j1] += w0 * b1;
      c1[j1] += w1 * b1;
      c0[j2] += w0 * b2;
      c1[j2] += w1 * b2;
      c2[j2] += w2 * b2;
      c0[j3] += w0 * b3;
      c1[j3] += w1 * b3;
      c2[j3] += w2 * b3;
      c3[j3] += w3 * b3;
      for (int q = p + 4; q < end; ++q) {
        const int jq = b.index[q];
        const double bq = b.value[q];
        c0[jq] += w0 * bq;
        c1[jq] += w1 * bq;
        c2[jq] += w2 * bq;
        c3[jq] += w3 * bq;
      }
    }
    for (; p + 1 < end; p += 2) {
      const int ja = b.index[p], jb = b.index[p + 1];
      const double ba = b.value[p], bb = b.value[p + 1];
      w.data_vector[ja] += wd * ba;
      w.data_vector[jb] += wd * bb;
      const double wa = wi * ba, wb = wi * bb;
      double* column_a = f + static_cast<std::size_t>(ja) * s_count;
      double* column_b = f + static_cast<std::size_t>(jb) * s_count;
      column_a[ja] += wa * ba;
      for (int q = p + 1; q < end; ++q) {
        const int jq = b.index[q];
        const double bq = b.value[q];
        column_a[jq] += wa * bq;
        column_b[jq] += wb * bq;
      }
    }
    if (p < end) {
      const int jp = b.index[p];
      const double bp = b.value[p];
      w.data_vector[jp] += wd * bp;
      f[static_cast<std::size_t>(jp) * s_count + jp] += wi * bp * bp;
    }
  }
}

bool same_pattern(const SparseMatrix& a, const std::vector<int>& outer,
                  const std::vector<int>& inner) {
  const int cols = static_cast<int>(a.outerSize());
  if (static_cast<int>(outer.size()) != cols + 1 ||
      static_cast<int>(inner.size()) != a.nonZeros())
    return false;
  return std::equal(a.outerIndexPtr(), a.outerIndexPtr() + cols + 1, outer.begin()) &&
         std::equal(a.innerIndexPtr(), a.innerIndexPtr() + a.nonZeros(), inner.begin());
}

void remember_pattern(const SparseMatrix& a, std::vector<int>& outer, std::vector<int>& inner) {
  outer.assign(a.outerIndexPtr(), a.outerIndexPtr() + a.outerSize() + 1);
  inner.assign(a.innerIndexPtr(), a.innerIndexPtr() + a.nonZeros());
}

// Dense lower triangle -> compressed sparse lower triangle (exact zeros dropped).
void dense_lower_to_sparse(const Eigen::MatrixXd& dense, SparseMatrix& out) {
  const int n = static_cast<int>(dense.rows());
  int nnz = 0;
  for (int c = 0; c < n; ++c)
    for (int r = c; r < n; ++r) nnz += dense(r, c) != 0.0;
  out.resize(n, n);
  out.resizeNonZeros(nnz);
  int* outer = out.outerIndexPtr();
  int* inner = out.innerIndexPtr();
  double* value = out.valuePtr();
  int k = 0;
  for (int c = 0; c < n; ++c) {
    outer[c] = k;
    const double* column = dense.data() + static_cast<std::size_t>(c) * n;
    for (int r = c; r < n; ++r)
      if (column[r] != 0.0) {
        inner[k] = r;
        value[k] = column[r];
        ++k;
      }
  }
  outer[n] = k;
  if (!out.isCompressed()) out.makeCompressed();
}

void not_positive_definite(const char* what, int size) {
  throw core::NumericalError(std::string("inversion: ") + what +
                             " is not positive definite (Cholesky failed) for " +
                             std::to_string(size) +
                             " source pixels; expected a positive-definite matrix");
}

// Numeric factorisation, after the symbolic analysis when the pattern is new; false when
// the matrix is not positive definite.
template <class Factor>
bool sparse_factorise(Factor& factor, const SparseMatrix& a, bool analyse) {
  if (analyse) factor.analyzePattern(a);
  factor.factorize(a);
  return factor.info() == Eigen::Success;
}

double simplicial_log_det(
    const Eigen::SimplicialLLT<SparseMatrix, Eigen::Lower, Eigen::AMDOrdering<int>>& factor) {
  const SparseMatrix& l = factor.matrixL().nestedExpression();
  double total = 0;
  for (int c = 0; c < l.outerSize(); ++c) {
    // Column c of L starts with its diagonal entry.
    const double d = l.valuePtr()[l.outerIndexPtr()[c]];
    if (!(d > 0)) return std::nan("");
    total += std::log(d);
  }
  return 2.0 * total;
}

// ln det H when its direct Cholesky fails: H = L_w + eps I with L_w a connected weighted
// graph Laplacian whose smallest non-zero eigenvalue dwarfs eps (lambda^2 >~ 1e8 eps), so
// the pivot of the constant direction drowns in round-off. Then
//   det H = eps * prod_{k>=2} (mu_k + eps) ~= eps * n * det(L_grounded)
// (matrix-tree theorem: prod of the non-zero Laplacian eigenvalues = n * det of the
// Laplacian with one row and column removed), with relative error O(eps / mu_2).
double grounded_log_det(const LowerMatrix& h, double eps) {
  const int n = h.size;
  if (n < 2 || !(eps > 0)) return std::nan("");
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(h.row.size());
  for (int c = 0; c + 1 < n; ++c)
    for (int k = h.column_start[c]; k < h.column_start[c + 1]; ++k)
      if (h.row[k] < n - 1) entries.emplace_back(h.row[k], c, h.value[k]);
  SparseMatrix grounded(n - 1, n - 1);
  grounded.setFromTriplets(entries.begin(), entries.end());
  Eigen::SimplicialLLT<SparseMatrix, Eigen::Lower, Eigen::AMDOrdering<int>> llt(grounded);
  if (llt.info() != Eigen::Success) return std::nan("");
  return std::log(eps) + std::log(static_cast<double>(n)) + simplicial_log_det(llt);
}

}  // namespace

MappingOperators mapping_operators(const InversionProblem& problem, const double* traced_x,
                                   const double* traced_y, const Points& centres) {
  InversionWorkspace workspace;
  MappingOperators out;
  StageTimes times;
  prepare(problem, traced_x, traced_y, centres, workspace.impl(), out.source_centres, times);
  out.mapping = workspace.impl().mapping;
  out.blurred = workspace.impl().blurred;
  for (int& j : out.mapping.index) j = workspace.impl().order[j];  // the caller's numbering
  for (int& j : out.blurred.index) j = workspace.impl().order[j];
  return out;
}

InversionResult solve(const InversionProblem& problem, const double* traced_x,
                      const double* traced_y, const Points& centres,
                      const Regularisation& regularisation, InversionWorkspace* workspace) {
  InversionWorkspace local;
  InversionWorkspace::Impl& w = workspace ? workspace->impl() : local.impl();
  InversionResult result;
  StageTimes& times = result.times;
  const auto start = Clock::now();
  // Steps 1-5 depend only on the traced sub-pixels and centres (and the fixed problem):
  // when they equal the previous call's on this workspace, F, D, M, B and the mesh are
  // reused bit for bit (settings.reuse_unchanged_tracing; only H, the factorisation and the
  // evidence depend on the regularisation coefficients a mass-fixed search samples).
  const int nsub = problem.sub_pixel_count();
  const bool reuse_allowed = problem.settings().reuse_unchanged_tracing;
  // The last call's traced sub-pixels are w.sub_x/y (relocated) with the moved ones put
  // back; a different tracing usually differs at the first sub-pixel, so this costs nothing
  // when the mass changes.
  auto same_sub_pixels = [&] {
    if (static_cast<int>(w.sub_x.size()) != nsub) return false;
    std::size_t m = 0;
    for (int k = 0; k < nsub; ++k) {
      double x = w.sub_x[k], y = w.sub_y[k];
      if (m < w.moved.size() && w.moved[m] == k) x = w.moved_x[m], y = w.moved_y[m], ++m;
      if (traced_x[k] != x || traced_y[k] != y) return false;
    }
    return true;
  };
  const bool same_inputs =
      reuse_allowed && w.inputs_valid && w.input_cx.size() == centres.x.size() &&
      w.input_cy.size() == centres.y.size() &&
      std::equal(centres.x.begin(), centres.x.end(), w.input_cx.begin()) &&
      std::equal(centres.y.begin(), centres.y.end(), w.input_cy.begin()) && same_sub_pixels();
  auto clock = Clock::now();
  if (same_inputs && w.prepared_valid) {
    result.source_centres = w.prepared_centres;
    const int count = static_cast<int>(w.prepared_data_vector.size());
    w.curvature.resize(count, count);
    for (int c = 0; c < count; ++c)
      std::copy(w.prepared_curvature.data() + static_cast<std::size_t>(c) * count + c,
                w.prepared_curvature.data() + static_cast<std::size_t>(c + 1) * count,
                w.curvature.data() + static_cast<std::size_t>(c) * count + c);
    w.data_vector = w.prepared_data_vector;
    result.reused_tracing = true;
    times.curvature = elapsed_ms(clock);
  } else {
    w.prepared_valid = false;
    w.inputs_valid = false;
    w.prepared_mesh = std::make_unique<SourceMesh>(
        prepare(problem, traced_x, traced_y, centres, w, result.source_centres, times));
    clock = Clock::now();
    add_curvature(problem, w);
    times.curvature = elapsed_ms(clock);
    if (reuse_allowed) {  // (the one-time copy below counts in times.total only)
      if (same_inputs) {  // the second call in a row with these inputs: keep steps 1-5
        w.prepared_curvature = w.curvature;
        w.prepared_data_vector = w.data_vector;
        w.prepared_centres = result.source_centres;
        w.prepared_valid = true;
      } else {
        w.input_cx = centres.x;
        w.input_cy = centres.y;
      }
      w.inputs_valid = true;
    }
    clock = Clock::now();
  }
  const SourceMesh& mesh = *w.prepared_mesh;
  const int s_count = mesh.size();
  const int n = problem.pixel_count();
  const auto& inverse_variance = problem.inverse_variance();
  const auto& data = problem.image().data;
  const SparseRows& b = w.blurred;

  double* f = w.curvature.data();

  // H, and F + H in place.
  const std::vector<double> edges = regularisation_edge_weights(regularisation, mesh, w.mapping);
  const LowerMatrix h =
      regularisation_matrix(mesh, edges, problem.settings().regularisation_diagonal);
  for (int c = 0; c < s_count; ++c)
    for (int k = h.column_start[c]; k < h.column_start[c + 1]; ++k)
      f[static_cast<std::size_t>(c) * s_count + h.row[k]] += h.value[k];
  times.regularisation = elapsed_ms(clock);

  // Cholesky of F + H.
  Eigen::VectorXd s;
  double log_det_system = 0;
  const Solver solver = problem.settings().solver;
  if (solver == Solver::kTiled) {
    if (!tiled_cholesky_in_place(w.curvature, problem.settings().cholesky_tile, &result.factor_tiles))
      not_positive_definite("F + H", s_count);
    const auto diagonal = w.curvature.diagonal();
    for (int j = 0; j < s_count; ++j) {
      if (!(diagonal[j] > 0)) not_positive_definite("F + H", s_count);
      log_det_system += std::log(diagonal[j]);
    }
    log_det_system *= 2.0;
    times.factorisation = elapsed_ms(clock);
    const Eigen::MatrixXd& factor = w.curvature;
    s = factor.triangularView<Eigen::Lower>().solve(w.data_vector);
    factor.triangularView<Eigen::Lower>().transpose().solveInPlace(s);
  } else if (solver == Solver::kDense) {
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(w.curvature);
    if (llt.info() != Eigen::Success) not_positive_definite("F + H", s_count);
    const auto diagonal = w.curvature.diagonal();
    for (int j = 0; j < s_count; ++j) {
      if (!(diagonal[j] > 0)) not_positive_definite("F + H", s_count);
      log_det_system += std::log(diagonal[j]);
    }
    log_det_system *= 2.0;
    times.factorisation = elapsed_ms(clock);
    s = llt.solve(w.data_vector);
  } else {
    dense_lower_to_sparse(w.curvature, w.system);
    const bool analyse = static_cast<int>(solver) != w.system_solver ||
                         !same_pattern(w.system, w.system_pattern_outer, w.system_pattern_inner);
    if (analyse) {
      remember_pattern(w.system, w.system_pattern_outer, w.system_pattern_inner);
      w.system_solver = static_cast<int>(solver);
      ++result.symbolic_analyses;
    }
    if (solver == Solver::kEigenSimplicial) {
      if (!sparse_factorise(w.eigen_llt, w.system, analyse)) not_positive_definite("F + H", s_count);
      log_det_system = simplicial_log_det(w.eigen_llt);
      times.factorisation = elapsed_ms(clock);
      s = w.eigen_llt.solve(w.data_vector);
    } else if (solver == Solver::kCholmodSimplicial) {
      if (!sparse_factorise(w.cholmod_simplicial, w.system, analyse)) not_positive_definite("F + H", s_count);
      log_det_system = w.cholmod_simplicial.logDeterminant();
      times.factorisation = elapsed_ms(clock);
      s = w.cholmod_simplicial.solve(w.data_vector);
    } else {
      if (!sparse_factorise(w.cholmod_supernodal, w.system, analyse)) not_positive_definite("F + H", s_count);
      log_det_system = w.cholmod_supernodal.logDeterminant();
      times.factorisation = elapsed_ms(clock);
      s = w.cholmod_supernodal.solve(w.data_vector);
    }
  }
  if (!std::isfinite(log_det_system)) not_positive_definite("F + H", s_count);

  // ln det H. Directly by a sparse Cholesky of H (its pattern is the mesh graph) while the
  // edge weights are small; for strong regularisation the constant direction's pivot
  // (~eps) drowns in round-off (~1e-16 lambda^2), so the grounded-Laplacian identity is
  // used instead (exact to O(eps / mu_2); settings.grounded_log_det_ratio picks the switch).
  const double eps = problem.settings().regularisation_diagonal;
  const double min_edge = edges.empty() ? 0.0 : *std::min_element(edges.begin(), edges.end());
  double log_det_reg = std::nan("");
  if (!(eps > 0)) {
    // A graph Laplacian always has the constant vector in its null space.
  } else if (min_edge >= problem.settings().grounded_log_det_ratio * eps) {
    log_det_reg = grounded_log_det(h, eps);
  } else {
    w.reg = Eigen::Map<const SparseMatrix>(s_count, s_count, static_cast<int>(h.row.size()),
                                           h.column_start.data(), h.row.data(), h.value.data());
    const bool analyse_reg = !same_pattern(w.reg, w.reg_pattern_outer, w.reg_pattern_inner);
    if (analyse_reg) remember_pattern(w.reg, w.reg_pattern_outer, w.reg_pattern_inner);
    if (analyse_reg) w.reg_llt.analyzePattern(w.reg);
    w.reg_llt.factorize(w.reg);
    if (w.reg_llt.info() == Eigen::Success) log_det_reg = simplicial_log_det(w.reg_llt);
    if (!std::isfinite(log_det_reg)) w.reg_pattern_outer.clear();  // fresh analysis next time
  }
  if (!std::isfinite(log_det_reg))
    throw core::NumericalError(
        "inversion: the regularisation matrix H is singular or not positive definite "
        "(Cholesky failed) for " + std::to_string(s_count) +
        " source pixels; expected a positive-definite H (check the coefficients)");
  times.determinants = elapsed_ms(clock);

  // Solution checks, model image, chi^2 and the evidence.
  result.source_values.resize(s_count);
  for (int j = 0; j < s_count; ++j) result.source_values[w.order[j]] = s[j];
  for (int j = 0; j < s_count; ++j)
    if (!std::isfinite(s[j]))
      throw core::NumericalError("inversion: the reconstructed source is not finite at pixel " +
                                 std::to_string(j) + "; expected finite values");
  const double tolerance = problem.settings().uniform_solution_tolerance;
  if (tolerance > 0) {
    const auto [lo, hi] = std::minmax_element(result.source_values.begin(),
                                              result.source_values.end());
    if (*hi - *lo < tolerance)
      throw core::NumericalError(
          "inversion: degenerate solution, all " + std::to_string(s_count) +
          " source values agree; got a spread of " + core::to_string_exact(*hi - *lo) +
          "; expected at least " + core::to_string_exact(tolerance));
  }
  result.model_image.assign(n, 0.0);
  double chi2 = 0;
  for (int i = 0; i < n; ++i) {
    double model = 0;
    for (int p = b.start[i]; p < b.start[i + 1]; ++p) model += b.value[p] * s[b.index[p]];
    result.model_image[i] = model;
    const double residual = data[i] - model;
    chi2 += residual * residual * inverse_variance[i];
  }
  result.chi2 = chi2;
  result.regularisation_term = quadratic_form(h, std::span<const double>(s.data(), s_count));
  result.log_det_curvature_reg = log_det_system;
  result.log_det_reg = log_det_reg;
  result.noise_normalisation = problem.noise_normalisation();
  result.log_evidence = -0.5 * (result.chi2 + result.regularisation_term + log_det_system -
                                log_det_reg + result.noise_normalisation);
  if (!std::isfinite(result.log_evidence))
    throw core::NumericalError("inversion: the log evidence is not finite; got " +
                               core::to_string_exact(result.log_evidence) +
                               "; expected a finite value");
  times.evidence = elapsed_ms(clock);
  times.total = Clock::now() - start;
  return result;
}

}  // namespace sublens::inversion
