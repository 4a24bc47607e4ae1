// PSF convolution of a model image restricted to a mask, with a blurring region, as a
// precomputed operator (called inside every likelihood evaluation).
//
//   out(p) = sum_k K(k) m(p - k)      for every used pixel p of the mask,
// where m is the model image. Light from pixels just outside the mask blurs into it, so the
// caller evaluates m on the mask pixels *and* on the blurring pixels: the pixels outside the
// mask (inside the image) whose kernel footprint overlaps a mask pixel (PyAutoArray's
// blurring mask). The result equals a brute-force convolution of the full image restricted to
// the mask; pixels beyond the image edge count as zero (keep the mask half a kernel inside
// the image, or pad the image, for exact edges).
//
// Implementation: the inputs are scattered into a zero-padded dense frame over the mask's
// bounding box. The mask pixels are grouped into runs of consecutive pixels of one row; for
// each run and kernel tap, out[run] += K(tap) * frame[run shifted by the tap], a unit-stride
// axpy that vectorises across the run (no index lists in the inner loop).
//
// Separable kernels (opt-in): a kernel that is an outer product K(a, b) = u(a) v(b) to
// rounding (the Gaussian PSF of Table 1, exp(-dx^2/2s^2) exp(-dy^2/2s^2)) is applied as a
// horizontal 1-D pass over the frame rows the outputs reach, then a vertical one on the mask
// pixels: kx + ky taps per pixel instead of kx * ky (18 instead of 81 for 9x9). The sums then
// differ from the 2-D ones by rounding only (~1e-16 relative). Off by default, so simulate's
// images stay bit-for-bit what they were (finished searches are reused by their dataset's hash).
#pragma once

#include <cstddef>
#include <vector>

#include "imaging/mask.hpp"
#include "imaging/psf.hpp"

namespace sublens::imaging {

class Convolver {
 public:
  // separable: use the two 1-D passes when the kernel is an outer product (see above).
  Convolver(const Mask& mask, const Psf& psf, bool separable = false);

  int ny() const { return ny_; }
  int nx() const { return nx_; }
  // Flat row-major image indices (iy * nx + ix) of the mask and blurring pixels.
  const std::vector<int>& mask_pixels() const { return mask_pixels_; }
  const std::vector<int>& blurring_pixels() const { return blurring_pixels_; }
  Mask blurring_mask() const;
  // Whether convolve uses the two 1-D passes (asked for, and the kernel is separable).
  bool separable() const { return !column_kernel_.empty(); }

  // out[i] for the i-th mask pixel; blurring_values may be nullptr (zero outside the mask,
  // which is what a pixelised source's mapping matrix uses). Thread-safe (per-thread frame).
  void convolve(const double* mask_values, const double* blurring_values, double* out) const;
  std::vector<double> convolve(const std::vector<double>& mask_values,
                               const std::vector<double>& blurring_values) const;

 private:
  int ny_ = 0, nx_ = 0;
  int frame_nx_ = 0, frame_ny_ = 0;
  int kernel_nx_ = 0, kernel_ny_ = 0;
  std::vector<int> mask_pixels_, blurring_pixels_;
  std::vector<int> mask_frame_, blurring_frame_;  // frame positions of the inputs
  struct Run {
    int output;      // index of the run's first mask pixel
    int length;      // consecutive mask pixels in one image row
    int frame_base;  // frame position of the first pixel's footprint corner
  };
  std::vector<Run> runs_;
  std::vector<double> flipped_kernel_;            // K(2m - a, 2m - b), row-major
  // Separable form: flipped_kernel_(a, b) = column_kernel_[a] * row_kernel_[b] (empty if not
  // used). The horizontal pass fills, for frame row r, the columns [row_begin_[r], row_end_[r])
  // of a (frame_ny_ x mask width) buffer: those the vertical pass of some output reads.
  std::vector<double> column_kernel_, row_kernel_;
  std::vector<int> row_begin_, row_end_;
  int mask_width_ = 0;
  void convolve_separable(const double* frame, double* out) const;
};

// Full-image convolution with zeros beyond the edges (a convenience over Convolver).
io::Image convolve_image(const io::Image& image, const Psf& psf);

}  // namespace sublens::imaging
