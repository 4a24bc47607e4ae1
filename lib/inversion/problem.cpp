#include "inversion/problem.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "core/error.hpp"
#include "io/fits.hpp"

namespace sublens::inversion {
namespace {

core::Location field(const std::string& name) { return {"inversion problem", name}; }

std::string count(std::size_t n) { return std::to_string(n); }

}  // namespace

InversionProblem::InversionProblem(ImagePlane image, InversionSettings settings)
    : image_(std::move(image)), settings_(settings) {
  const ImagePlane& im = image_;
  if (im.nx <= 0 || im.ny <= 0)
    throw core::InputError(field("nx, ny"), "image grid must be non-empty",
                           count(im.nx) + " x " + count(im.ny), "positive sizes");
  if (!(im.pixel_scale > 0) || !std::isfinite(im.pixel_scale))
    throw core::InputError(field("pixel_scale"), "pixel scale must be positive",
                           core::to_string_exact(im.pixel_scale), "> 0");
  if (settings_.sub_grid < 1)
    throw core::InputError(field("sub_grid"), "inversion sub-grid must be at least 1",
                           count(settings_.sub_grid), ">= 1");
  const std::size_t n = im.masked_pixels.size();
  if (n == 0) throw core::InputError(field("masked_pixels"), "the mask is empty", "0", ">= 1");
  if (im.data.size() != n)
    throw core::InputError(field("data"), "one data value per masked pixel needed",
                           count(im.data.size()), count(n));
  if (im.noise.size() != n)
    throw core::InputError(field("noise"), "one noise value per masked pixel needed",
                           count(im.noise.size()), count(n));
  if (im.psf_nx < 1 || im.psf_ny < 1 || im.psf_nx % 2 == 0 || im.psf_ny % 2 == 0)
    throw core::InputError(field("psf"), "PSF kernel sides must be odd",
                           count(im.psf_nx) + " x " + count(im.psf_ny), "odd sizes");
  if (im.psf.size() != static_cast<std::size_t>(im.psf_nx) * im.psf_ny)
    throw core::InputError(field("psf"), "PSF kernel size does not match its shape",
                           count(im.psf.size()), count(im.psf_nx * im.psf_ny));

  const int total = im.nx * im.ny;
  flat_to_masked_.assign(total, -1);
  pixel_x_.resize(n);
  pixel_y_.resize(n);
  inverse_variance_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const int flat = im.masked_pixels[i];
    if (flat < 0 || flat >= total)
      throw core::InputError(field("masked_pixels[" + count(i) + "]"),
                             "masked pixel outside the image", count(flat),
                             "0 .. " + count(total - 1));
    if (flat_to_masked_[flat] >= 0)
      throw core::InputError(field("masked_pixels[" + count(i) + "]"),
                             "masked pixel listed twice", count(flat), "distinct indices");
    flat_to_masked_[flat] = static_cast<int>(i);
    const double sigma = im.noise[i];
    if (!(sigma > 0) || !std::isfinite(sigma))
      throw core::InputError(field("noise[" + count(i) + "]"), "noise must be positive",
                             core::to_string_exact(sigma), "finite > 0");
    if (!std::isfinite(im.data[i]))
      throw core::InputError(field("data[" + count(i) + "]"), "data must be finite",
                             core::to_string_exact(im.data[i]), "a finite value");
    inverse_variance_[i] = 1.0 / (sigma * sigma);
    noise_normalisation_ += std::log(2.0 * std::numbers::pi * sigma * sigma);
    pixel_x_[i] = io::pixel_offset(flat % im.nx, im.nx, im.pixel_scale);
    pixel_y_[i] = io::pixel_offset(flat / im.nx, im.ny, im.pixel_scale);
    mask_centre_x_ += pixel_x_[i];
    mask_centre_y_ += pixel_y_[i];
  }
  mask_centre_x_ /= static_cast<double>(n);
  mask_centre_y_ /= static_cast<double>(n);
  for (double v : im.psf)
    if (!std::isfinite(v))
      throw core::InputError(field("psf"), "PSF kernel must be finite", core::to_string_exact(v),
                             "finite values");

  // Sub-pixel centres.
  const int sub = settings_.sub_grid;
  sub_x_.resize(n * sub * sub);
  sub_y_.resize(n * sub * sub);
  for (std::size_t i = 0; i < n; ++i)
    for (int sy = 0; sy < sub; ++sy)
      for (int sx = 0; sx < sub; ++sx) {
        const std::size_t k = i * sub * sub + sy * sub + sx;
        sub_x_[k] = pixel_x_[i] + ((sx + 0.5) / sub - 0.5) * im.pixel_scale;
        sub_y_[k] = pixel_y_[i] + ((sy + 0.5) / sub - 0.5) * im.pixel_scale;
      }

  // Gather form of the PSF: output pixel i receives K[hy+dy][hx+dx] * input at i - (dx, dy).
  const int hx = im.psf_nx / 2, hy = im.psf_ny / 2;
  blurring_.start.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int ix = im.masked_pixels[i] % im.nx, iy = im.masked_pixels[i] / im.nx;
    for (int dy = -hy; dy <= hy; ++dy)
      for (int dx = -hx; dx <= hx; ++dx) {
        const double weight = im.psf[(hy + dy) * im.psf_nx + (hx + dx)];
        if (weight == 0.0) continue;
        const int k = masked_index(ix - dx, iy - dy);
        if (k < 0) continue;
        blurring_.index.push_back(k);
        blurring_.value.push_back(weight);
      }
    blurring_.start[i + 1] = static_cast<int>(blurring_.index.size());
  }

  // The stamping frame: the masked pixels' bounding box plus a kernel half-size each side.
  {
    int xmin = im.nx, xmax = -1, ymin = im.ny, ymax = -1;
    for (int flat : im.masked_pixels) {
      xmin = std::min(xmin, flat % im.nx), xmax = std::max(xmax, flat % im.nx);
      ymin = std::min(ymin, flat / im.nx), ymax = std::max(ymax, flat / im.nx);
    }
    PsfFrame& frame = psf_frame_;
    frame.nx = xmax - xmin + 1 + 2 * hx;
    frame.ny = ymax - ymin + 1 + 2 * hy;
    frame.frame_to_masked.assign(static_cast<std::size_t>(frame.nx) * frame.ny, -1);
    frame.position.resize(n);
    frame.frame_x.resize(n);
    frame.frame_y.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const int fx = im.masked_pixels[i] % im.nx - xmin + hx, fy = im.masked_pixels[i] / im.nx - ymin + hy;
      frame.frame_x[i] = fx;
      frame.frame_y[i] = fy;
      frame.position[i] = fy * frame.nx + fx;
      frame.frame_to_masked[frame.position[i]] = static_cast<int>(i);
    }
  }

  // Edge pixels: an 8-neighbour outside the mask (or the image).
  for (std::size_t i = 0; i < n; ++i) {
    const int ix = im.masked_pixels[i] % im.nx, iy = im.masked_pixels[i] / im.nx;
    bool edge = false;
    for (int dy = -1; dy <= 1 && !edge; ++dy)
      for (int dx = -1; dx <= 1 && !edge; ++dx)
        if ((dx || dy) && masked_index(ix + dx, iy + dy) < 0) edge = true;
    if (edge) edge_pixels_.push_back(static_cast<int>(i));
  }
}

int InversionProblem::masked_index(int ix, int iy) const {
  if (ix < 0 || iy < 0 || ix >= image_.nx || iy >= image_.ny) return -1;
  return flat_to_masked_[iy * image_.nx + ix];
}

std::vector<int> circular_mask(int nx, int ny, double pixel_scale, double radius,
                               double centre_x, double centre_y) {
  std::vector<int> pixels;
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix) {
      const double x = io::pixel_offset(ix, nx, pixel_scale) - centre_x;
      const double y = io::pixel_offset(iy, ny, pixel_scale) - centre_y;
      if (x * x + y * y <= radius * radius) pixels.push_back(iy * nx + ix);
    }
  return pixels;
}

}  // namespace sublens::inversion
