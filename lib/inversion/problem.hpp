// The fixed part of a pixelised source inversion: the masked image, its noise, the PSF
// and the mask geometry. InversionProblem precomputes, once, what never changes between
// likelihood calls: the PSF blurring operator restricted to the masked pixels, the noise
// weights 1/sigma^2, the noise normalisation sum ln(2 pi sigma^2), the mask's edge pixels
// and the image-plane sub-pixel grid. It is immutable after construction, so any number of
// threads may share one.
//
// Image convention (lib/io/fits.hpp): pixel (ix, iy) with row 0 at the bottom has its centre
// at x = (ix - (nx-1)/2) s, y = (iy - (ny-1)/2) s [arcsec]; flat index iy * nx + ix.
// Sub-pixels: sub_grid x sub_grid per pixel, centres at offsets ((k + 1/2)/n - 1/2) s,
// ordered sub-row by sub-row from the bottom, x fastest; pixels in masked-pixel order.
//
// PSF blurring (notes/pyautolens.md §6.2): each source pixel's image is convolved with the
// kernel only among the masked pixels; light that would land outside the mask is dropped
// and pixels just outside the mask contribute nothing (PyAutoArray convolve_mapping_matrix).
// The kernel K (odd nx x ny, row 0 at the bottom, centre at the middle) spreads light at
// pixel k to pixel k + (dx, dy) with weight K[hy + dy][hx + dx] (a convolution).
#pragma once

#include <cstdint>
#include <vector>

#include "inversion/settings.hpp"

namespace sublens::inversion {

struct ImagePlane {
  int nx = 0, ny = 0;        // full image grid
  double pixel_scale = 0;    // arcsec per pixel
  std::vector<int> masked_pixels;  // flat indices of the pixels inside the mask (any order)
  std::vector<double> data;        // per masked pixel [e-/pixel/s]
  std::vector<double> noise;       // per masked pixel, sigma > 0
  int psf_nx = 1, psf_ny = 1;      // odd
  std::vector<double> psf;         // psf_ny * psf_nx, row-major, row 0 at the bottom
};

// Row-compressed sparse rows: row r holds entries [start[r], start[r+1]).
struct SparseRows {
  std::vector<int> start;
  std::vector<int> index;
  std::vector<double> value;
  int rows() const { return start.empty() ? 0 : static_cast<int>(start.size()) - 1; }
};

class InversionProblem {
 public:
  // Validates everything (InputError naming the field on failure).
  InversionProblem(ImagePlane image, InversionSettings settings = {});

  const ImagePlane& image() const { return image_; }
  const InversionSettings& settings() const { return settings_; }
  int pixel_count() const { return static_cast<int>(image_.masked_pixels.size()); }
  int sub_pixels_per_pixel() const { return settings_.sub_grid * settings_.sub_grid; }
  int sub_pixel_count() const { return pixel_count() * sub_pixels_per_pixel(); }

  // Image-plane centres of the masked pixels and of their sub-pixels (the points the caller
  // traces to the source plane, in the order solve() expects them).
  const std::vector<double>& pixel_x() const { return pixel_x_; }
  const std::vector<double>& pixel_y() const { return pixel_y_; }
  const std::vector<double>& sub_pixel_x() const { return sub_x_; }
  const std::vector<double>& sub_pixel_y() const { return sub_y_; }

  // Masked-pixel index of flat pixel (ix, iy), or -1 outside the mask / the image.
  int masked_index(int ix, int iy) const;

  // Blurring operator as gather rows: row i lists (masked pixel k, K weight) with
  // blurred[i] = sum_k K * unblurred[k].
  const SparseRows& blurring() const { return blurring_; }

  // The same operator as dense stamps on a zero-padded frame over the mask's bounding box
  // grown by the kernel half-sizes: light w at masked pixel k adds w K[a][b] to frame cell
  // frame_position[k] + (a - hy) stride + (b - hx), contiguous in b (unit-stride axpys
  // instead of an index list per tap); frame_to_masked maps a frame cell back to its
  // masked pixel (-1 outside the mask, where the light is dropped).
  struct PsfFrame {
    int nx = 0, ny = 0;                // frame size; stride = nx
    std::vector<int> position;        // per masked pixel: frame cell
    std::vector<int> frame_x, frame_y;  // per masked pixel: frame column and row
    std::vector<int> frame_to_masked;  // per frame cell
  };
  const PsfFrame& psf_frame() const { return psf_frame_; }
  // 1 / sigma^2 per masked pixel.
  const std::vector<double>& inverse_variance() const { return inverse_variance_; }
  // sum_i ln(2 pi sigma_i^2).
  double noise_normalisation() const { return noise_normalisation_; }
  // Masked pixels with at least one of their 8 neighbours outside the mask: their traced
  // sub-pixels form the border of notes/pyautolens.md §6.1.
  const std::vector<int>& edge_pixels() const { return edge_pixels_; }
  // Mean of the masked-pixel centres (the mask centre used by the magnification grid).
  double mask_centre_x() const { return mask_centre_x_; }
  double mask_centre_y() const { return mask_centre_y_; }

 private:
  ImagePlane image_;
  InversionSettings settings_;
  std::vector<int> flat_to_masked_;
  std::vector<double> pixel_x_, pixel_y_, sub_x_, sub_y_;
  SparseRows blurring_;
  PsfFrame psf_frame_;
  std::vector<double> inverse_variance_;
  double noise_normalisation_ = 0;
  std::vector<int> edge_pixels_;
  double mask_centre_x_ = 0, mask_centre_y_ = 0;
};

// Convenience: the flat indices of the pixels whose centres lie within radius of (cx, cy).
std::vector<int> circular_mask(int nx, int ny, double pixel_scale, double radius,
                               double centre_x = 0, double centre_y = 0);

}  // namespace sublens::inversion
