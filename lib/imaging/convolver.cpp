#include "imaging/convolver.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"

namespace sublens::imaging {

Convolver::Convolver(const Mask& mask, const Psf& psf, bool separable)
    : ny_(static_cast<int>(mask.rows())), nx_(static_cast<int>(mask.cols())) {
  const io::Image& kernel = psf.kernel();
  kernel_ny_ = static_cast<int>(kernel.rows());
  kernel_nx_ = static_cast<int>(kernel.cols());
  if (kernel_ny_ % 2 == 0 || kernel_nx_ % 2 == 0 || kernel_ny_ == 0) {
    throw core::InternalError("Convolver: kernel of even or zero size " + std::to_string(kernel_ny_) +
                              "x" + std::to_string(kernel_nx_));
  }
  const int hy = kernel_ny_ / 2, hx = kernel_nx_ / 2;
  mask_pixels_ = mask_pixel_indices(mask);
  if (mask_pixels_.empty()) throw core::InternalError("Convolver: the mask uses no pixel");

  // Blurring pixels: outside the mask, inside the image, within the kernel's reach of a mask pixel.
  Mask near = Mask::Constant(ny_, nx_, false);
  for (const int index : mask_pixels_) {
    const int iy = index / nx_, ix = index % nx_;
    for (int y = std::max(0, iy - hy); y <= std::min(ny_ - 1, iy + hy); ++y)
      for (int x = std::max(0, ix - hx); x <= std::min(nx_ - 1, ix + hx); ++x) near(y, x) = true;
  }
  for (int iy = 0; iy < ny_; ++iy)
    for (int ix = 0; ix < nx_; ++ix)
      if (near(iy, ix) && !mask(iy, ix)) blurring_pixels_.push_back(iy * nx_ + ix);

  // Frame: bounding box of the mask grown by the kernel half-sizes on every side, so each
  // output's footprint lies inside it; positions never written stay zero.
  int ymin = ny_, ymax = -1, xmin = nx_, xmax = -1;
  for (const int index : mask_pixels_) {
    ymin = std::min(ymin, index / nx_);
    ymax = std::max(ymax, index / nx_);
    xmin = std::min(xmin, index % nx_);
    xmax = std::max(xmax, index % nx_);
  }
  frame_nx_ = xmax - xmin + 1 + 2 * hx;
  frame_ny_ = ymax - ymin + 1 + 2 * hy;
  auto frame_of = [&](int index) {
    return (index / nx_ - ymin + hy) * frame_nx_ + (index % nx_ - xmin + hx);
  };
  for (std::size_t i = 0; i < mask_pixels_.size(); ++i) {
    const int index = mask_pixels_[i];
    mask_frame_.push_back(frame_of(index));
    const bool continues = i > 0 && index == mask_pixels_[i - 1] + 1 && index % nx_ != 0;
    if (continues) {
      ++runs_.back().length;
    } else {
      // Footprint corner (iy - hy, ix - hx) in frame coordinates.
      runs_.push_back({static_cast<int>(i), 1, (index / nx_ - ymin) * frame_nx_ + (index % nx_ - xmin)});
    }
  }
  for (const int index : blurring_pixels_) blurring_frame_.push_back(frame_of(index));
  flipped_kernel_.resize(static_cast<std::size_t>(kernel_ny_) * kernel_nx_);
  for (int a = 0; a < kernel_ny_; ++a)
    for (int b = 0; b < kernel_nx_; ++b)
      flipped_kernel_[a * kernel_nx_ + b] = kernel(kernel_ny_ - 1 - a, kernel_nx_ - 1 - b);
  if (!separable) return;

  // Rank 1 to rounding? u = the column through the largest tap, v = its row over that tap;
  // accepted when every tap equals u(a) v(b) within 1e-14 of the largest (a Gaussian's
  // products differ by a few ulp; any kernel that is not an outer product fails by far more).
  const auto largest = std::max_element(flipped_kernel_.begin(), flipped_kernel_.end(),
                                         [](double p, double q) { return std::abs(p) < std::abs(q); });
  const double pivot = *largest;
  if (pivot == 0.0) return;
  const int pa = static_cast<int>(largest - flipped_kernel_.begin()) / kernel_nx_;
  const int pb = static_cast<int>(largest - flipped_kernel_.begin()) % kernel_nx_;
  std::vector<double> u(kernel_ny_), v(kernel_nx_);
  for (int a = 0; a < kernel_ny_; ++a) u[a] = flipped_kernel_[a * kernel_nx_ + pb];
  for (int b = 0; b < kernel_nx_; ++b) v[b] = flipped_kernel_[pa * kernel_nx_ + b] / pivot;
  for (int a = 0; a < kernel_ny_; ++a)
    for (int b = 0; b < kernel_nx_; ++b)
      if (std::abs(flipped_kernel_[a * kernel_nx_ + b] - u[a] * v[b]) > 1e-14 * std::abs(pivot)) return;
  column_kernel_ = std::move(u);
  row_kernel_ = std::move(v);
  // The horizontal pass's columns per frame row: output (oy, ox) reads rows oy .. oy + ky - 1
  // of the buffer at column ox.
  mask_width_ = xmax - xmin + 1;
  row_begin_.assign(frame_ny_, mask_width_);
  row_end_.assign(frame_ny_, 0);
  for (const int index : mask_pixels_) {
    const int oy = index / nx_ - ymin, ox = index % nx_ - xmin;
    for (int r = oy; r < oy + kernel_ny_; ++r) {
      row_begin_[r] = std::min(row_begin_[r], ox);
      row_end_[r] = std::max(row_end_[r], ox + 1);
    }
  }
  for (int r = 0; r < frame_ny_; ++r) row_begin_[r] = std::min(row_begin_[r], row_end_[r]);
}

void Convolver::convolve_separable(const double* frame, double* out) const {
  thread_local std::vector<double> buffer;
  buffer.resize(static_cast<std::size_t>(frame_ny_) * mask_width_);  // read only where written
  double* h = buffer.data();
  const int kx = kernel_nx_, ky = kernel_ny_, stride = frame_nx_, width = mask_width_;
  const double* v = row_kernel_.data();
  const double* u = column_kernel_.data();
  // Blocks of kBlock outputs accumulate in registers over the taps, in tap order (a fixed trip
  // count GCC vectorises at -O2, as in convolve); the tails go one value at a time.
  constexpr int kBlock = 16;
  // Horizontal: h(r, c) = sum_b v(b) frame(r, c + b), unit stride in c.
  for (int r = 0; r < frame_ny_; ++r) {
    const int begin = row_begin_[r], end = row_end_[r];
    const double* fr = frame + static_cast<std::size_t>(r) * stride;
    double* hr = h + static_cast<std::size_t>(r) * width;
    int c = begin;
    for (; c + kBlock <= end; c += kBlock) {
      double acc[kBlock] = {};
      for (int b = 0; b < kx; ++b) {
        const double weight = v[b];
        for (int t = 0; t < kBlock; ++t) acc[t] += weight * fr[c + b + t];
      }
      for (int t = 0; t < kBlock; ++t) hr[c + t] = acc[t];
    }
    for (; c < end; ++c) {
      double sum = 0;
      for (int b = 0; b < kx; ++b) sum += v[b] * fr[c + b];
      hr[c] = sum;
    }
  }
  // Vertical, on each run of mask pixels: out(oy, ox) = sum_a u(a) h(oy + a, ox).
  for (const Run& run : runs_) {
    double* o = out + run.output;
    const int oy = run.frame_base / stride, ox = run.frame_base % stride;
    const double* base = h + static_cast<std::size_t>(oy) * width + ox;
    int j = 0;
    for (; j + kBlock <= run.length; j += kBlock) {
      double acc[kBlock] = {};
      for (int a = 0; a < ky; ++a) {
        const double weight = u[a];
        const double* row = base + static_cast<std::size_t>(a) * width + j;
        for (int t = 0; t < kBlock; ++t) acc[t] += weight * row[t];
      }
      for (int t = 0; t < kBlock; ++t) o[j + t] = acc[t];
    }
    for (; j < run.length; ++j) {
      double sum = 0;
      for (int a = 0; a < ky; ++a) sum += u[a] * base[static_cast<std::size_t>(a) * width + j];
      o[j] = sum;
    }
  }
}

Mask Convolver::blurring_mask() const {
  Mask mask = Mask::Constant(ny_, nx_, false);
  for (const int index : blurring_pixels_) mask.data()[index] = true;
  return mask;
}

void Convolver::convolve(const double* mask_values, const double* blurring_values,
                         double* out) const {
  // One frame per thread, reused across calls; zeroed each call because another Convolver
  // on this thread may have left values in it.
  thread_local std::vector<double> frame;
  frame.assign(static_cast<std::size_t>(frame_nx_) * frame_ny_, 0.0);
  double* f = frame.data();
  for (std::size_t i = 0; i < mask_frame_.size(); ++i) f[mask_frame_[i]] = mask_values[i];
  if (blurring_values) {
    for (std::size_t i = 0; i < blurring_frame_.size(); ++i) f[blurring_frame_[i]] = blurring_values[i];
  }
  if (separable()) {
    convolve_separable(f, out);
    return;
  }
  const int kx = kernel_nx_, ky = kernel_ny_, stride = frame_nx_;
  const double* k = flipped_kernel_.data();
  // Blocks of kBlock outputs accumulate in registers over all taps (a fixed trip count that
  // GCC vectorises at -O2); the tail of a run goes one pixel at a time.
  constexpr int kBlock = 8;
  for (const Run& run : runs_) {
    double* o = out + run.output;
    const double* base = f + run.frame_base;
    int j0 = 0;
    for (; j0 + kBlock <= run.length; j0 += kBlock) {
      double acc[kBlock] = {};
      for (int a = 0; a < ky; ++a) {
        const double* row = base + a * stride + j0;
        const double* krow = k + a * kx;
        for (int b = 0; b < kx; ++b) {
          const double weight = krow[b];
          for (int t = 0; t < kBlock; ++t) acc[t] += weight * row[b + t];
        }
      }
      for (int t = 0; t < kBlock; ++t) o[j0 + t] = acc[t];
    }
    for (; j0 < run.length; ++j0) {
      double sum = 0;
      for (int a = 0; a < ky; ++a) {
        const double* row = base + a * stride + j0;
        const double* krow = k + a * kx;
        for (int b = 0; b < kx; ++b) sum += krow[b] * row[b];
      }
      o[j0] = sum;
    }
  }
}

std::vector<double> Convolver::convolve(const std::vector<double>& mask_values,
                                        const std::vector<double>& blurring_values) const {
  if (mask_values.size() != mask_pixels_.size() ||
      (!blurring_values.empty() && blurring_values.size() != blurring_pixels_.size())) {
    throw core::InternalError("Convolver::convolve: " + std::to_string(mask_values.size()) + " + " +
                              std::to_string(blurring_values.size()) + " values for " +
                              std::to_string(mask_pixels_.size()) + " + " +
                              std::to_string(blurring_pixels_.size()) + " pixels");
  }
  std::vector<double> out(mask_pixels_.size());
  convolve(mask_values.data(), blurring_values.empty() ? nullptr : blurring_values.data(), out.data());
  return out;
}

io::Image convolve_image(const io::Image& image, const Psf& psf) {
  const Convolver convolver(full_mask(static_cast<int>(image.rows()), static_cast<int>(image.cols())), psf);
  std::vector<double> values(image.data(), image.data() + image.size());
  io::Image out(image.rows(), image.cols());
  convolver.convolve(values.data(), nullptr, out.data());
  return out;
}

}  // namespace sublens::imaging
