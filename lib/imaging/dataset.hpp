// The imaging dataset file (DESIGN.md §4): one multi-extension FITS so one file flows down a
// pipe. Extensions (all images share the pixel grid of DATA, io::fits.hpp's convention):
//   DATA       e-/pix/s, sky subtracted       keywords PIXSCALE [arcsec], EXPTIME [s],
//                                             ZLENS, ZSOURCE, SKY [e-/pix/s, subtracted]
//   NOISE      e-/pix/s, 1 sigma, > 0 everywhere
//   PSF        odd-sized kernel, sum 1
//   MASK       optional: 1 = pixel used in fits, 0 = left out (imaging::Mask convention)
//   NOISELESS  optional (simulate): the model image before noise, e-/pix/s
//   CENTRAL    optional (simulate): 1 on the central-image region whose noise was inflated
// The keywords are read from DATA, falling back to the primary HDU.
#pragma once

#include <optional>
#include <string>

#include "imaging/mask.hpp"
#include "imaging/psf.hpp"
#include "io/fits.hpp"
#include "io/provenance.hpp"

namespace sublens::imaging {

struct Dataset {
  io::Image data;
  io::Image noise;
  Psf psf;
  std::optional<Mask> mask;
  std::optional<io::Image> noiseless;
  std::optional<Mask> central_region;
  double pixel_scale = 0;      // arcsec
  double exposure_time = 0;    // s
  double sky_level = 0;        // e-/pix/s (already subtracted from DATA)
  double z_lens = 0;
  double z_source = 0;

  int ny() const { return static_cast<int>(data.rows()); }
  int nx() const { return static_cast<int>(data.cols()); }
};

// DataError naming `label`[HDU] for a missing HDU, mismatched sizes, non-finite values, a
// noise map with zeros, negatives or NaN, a bad PSF or mask, or bad keywords.
Dataset read_dataset(const std::string& local_path, const std::string& label = {});
// Atomic: the file exists complete or not at all; "-" writes the finished file to stdout.
void write_dataset(const std::string& target, const Dataset& dataset, const io::Provenance& provenance);
// The checks read_dataset applies, for datasets built in code.
void validate_dataset(const Dataset& dataset, const std::string& label);
// Hex sha256 of what a fit reads: every image (DATA, NOISE, PSF, MASK, NOISELESS, CENTRAL:
// shapes and values) and keyword (pixel scale, exposure time, sky, redshifts), not the FITS
// headers' provenance. The results' "dataset": {"sha256"} is this, so that a dataset rebuilt
// from the same inputs by another commit of the tools (its file differs only in the git commit
// of its header) is the same dataset: finished searches are reused and a grid accepts the fit.
std::string content_sha256(const Dataset& dataset);

}  // namespace sublens::imaging
