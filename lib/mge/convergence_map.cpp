#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 + Eigen AVX-512 (bug 105593)
#pragma GCC diagnostic ignored "-Wuninitialized"
#include "mge/convergence_map.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "geometry/ellipse.hpp"

namespace sublens::mge {

using core::DataError;
using core::Location;

double ConvergenceMap::inscribed_radius(double cx, double cy) const {
  const double x_last = x(nx() - 1), y_last = y(ny() - 1);
  return std::max(0.0, std::min({cx - x_first, x_last - cx, cy - y_first, y_last - cy}));
}

void require_finite(const ConvergenceMap& map) {
  for (int iy = 0; iy < map.ny(); ++iy) {
    for (int ix = 0; ix < map.nx(); ++ix) {
      if (!std::isfinite(map.values(iy, ix))) {
        throw DataError(Location{map.file, map.hdu}, "non-finite pixel value at (x, y) index (" +
                                                          std::to_string(ix) + ", " +
                                                          std::to_string(iy) + ")",
                        core::to_string_exact(map.values(iy, ix)), "finite values");
      }
    }
  }
}

ConvergenceMap read_convergence_map(const std::string& local_path, const std::string& given,
                                    const std::string& hdu) {
  io::FitsReader reader(local_path, given);
  if (!reader.has_hdu(hdu)) {
    throw DataError(Location{given, hdu}, "no such image extension", reader.describe_extensions(),
                    "an image HDU named " + hdu);
  }
  ConvergenceMap map;
  map.file = given;
  map.hdu = hdu;
  map.label = given + "[" + hdu + "]";
  map.values = reader.read_image(hdu);
  const auto cdelt1 = reader.keyword_double(hdu, "CDELT1");
  const auto cdelt2 = reader.keyword_double(hdu, "CDELT2");
  if (cdelt1 && cdelt2) {
    if (!(*cdelt1 > 0) || std::abs(*cdelt1 - *cdelt2) > 1e-9 * std::abs(*cdelt1)) {
      throw DataError(Location{given, hdu + "|CDELT1"}, "pixels must be square with x growing to the right",
                      core::to_string_exact(*cdelt1) + " x " + core::to_string_exact(*cdelt2),
                      "CDELT1 = CDELT2 > 0");
    }
    map.pixel_scale = *cdelt1;
    const double crpix1 = reader.keyword_double(hdu, "CRPIX1").value_or(0.5 * (map.nx() + 1));
    const double crpix2 = reader.keyword_double(hdu, "CRPIX2").value_or(0.5 * (map.ny() + 1));
    const double crval1 = reader.keyword_double(hdu, "CRVAL1").value_or(0.0);
    const double crval2 = reader.keyword_double(hdu, "CRVAL2").value_or(0.0);
    map.x_first = crval1 + (1.0 - crpix1) * map.pixel_scale;
    map.y_first = crval2 + (1.0 - crpix2) * map.pixel_scale;
  } else {
    const auto pixscale = reader.keyword_double(hdu, "PIXSCALE");
    if (!pixscale || !(*pixscale > 0)) {
      throw DataError(Location{given, hdu + "|PIXSCALE"}, "no pixel scale",
                      pixscale ? core::to_string_exact(*pixscale) : "no PIXSCALE or CDELT1/2",
                      "PIXSCALE > 0 [arcsec]");
    }
    map.pixel_scale = *pixscale;
    map.x_first = io::pixel_offset(0, map.nx(), map.pixel_scale);
    map.y_first = io::pixel_offset(0, map.ny(), map.pixel_scale);
  }
  map.z_lens = reader.keyword_double(hdu, "ZLENS");
  map.z_source = reader.keyword_double(hdu, "ZSOURCE");
  require_finite(map);
  return map;
}

ConvergenceMap make_centred_map(io::Image values, double pixel_scale, const std::string& label) {
  ConvergenceMap map;
  map.values = std::move(values);
  map.pixel_scale = pixel_scale;
  map.x_first = io::pixel_offset(0, map.nx(), pixel_scale);
  map.y_first = io::pixel_offset(0, map.ny(), pixel_scale);
  map.label = label;
  map.file = label;
  return map;
}

MapMoments map_moments(const ConvergenceMap& map, double fraction) {
  MapMoments moments;
  moments.peak = map.values.maxCoeff();
  const double level = fraction * moments.peak;
  double sum = 0, sx = 0, sy = 0;
  for (int iy = 0; iy < map.ny(); ++iy) {
    for (int ix = 0; ix < map.nx(); ++ix) {
      const double v = map.values(iy, ix);
      if (!(v >= level) || v <= 0) continue;
      sum += v;
      sx += v * map.x(ix);
      sy += v * map.y(iy);
    }
  }
  if (!(sum > 0)) return moments;
  moments.centre_x = sx / sum;
  moments.centre_y = sy / sum;
  double mxx = 0, mxy = 0, myy = 0;
  for (int iy = 0; iy < map.ny(); ++iy) {
    for (int ix = 0; ix < map.nx(); ++ix) {
      const double v = map.values(iy, ix);
      if (!(v >= level) || v <= 0) continue;
      const double dx = map.x(ix) - moments.centre_x, dy = map.y(iy) - moments.centre_y;
      mxx += v * dx * dx;
      mxy += v * dx * dy;
      myy += v * dy * dy;
    }
  }
  // Eigenvalues of the second-moment tensor give the axis ratio, its major axis the angle.
  const double trace = mxx + myy, det = mxx * myy - mxy * mxy;
  const double disc = std::sqrt(std::max(0.0, 0.25 * trace * trace - det));
  const double major = 0.5 * trace + disc, minor = std::max(0.0, 0.5 * trace - disc);
  moments.q = major > 0 ? std::clamp(std::sqrt(minor / major), 0.05, 1.0) : 1.0;
  moments.phi = 0.5 * std::atan2(2 * mxy, mxx - myy) / geometry::kDegree;
  return moments;
}

}  // namespace sublens::mge
