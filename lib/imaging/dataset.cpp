#include "imaging/dataset.hpp"

#include <cmath>

#include "core/error.hpp"
#include "io/atomic_output.hpp"

namespace sublens::imaging {

using core::DataError;
using core::Location;

namespace {

std::string size_text(const io::Image& image) {
  return std::to_string(image.cols()) + "x" + std::to_string(image.rows());
}

std::string pixel_text(const io::Image& image, Eigen::Index i) {
  return core::to_string_exact(image.data()[i]) + " at pixel (" + std::to_string(i % image.cols()) +
         ", " + std::to_string(i / image.cols()) + ")";
}

void require_same_size(const io::Image& image, const io::Image& data, const Location& where) {
  if (image.rows() != data.rows() || image.cols() != data.cols()) {
    throw DataError(where, "image size differs from DATA", size_text(image), size_text(data));
  }
}

void require_finite(const io::Image& image, const Location& where) {
  for (Eigen::Index i = 0; i < image.size(); ++i) {
    if (!std::isfinite(image.data()[i])) {
      throw DataError(where, "non-finite pixel value", pixel_text(image, i), "finite values");
    }
  }
}

Mask mask_from_image(const io::Image& image, const Location& where) {
  Mask mask(image.rows(), image.cols());
  for (Eigen::Index i = 0; i < image.size(); ++i) {
    const double value = image.data()[i];
    if (value != 0.0 && value != 1.0) {
      throw DataError(where, "mask values must be 0 or 1", pixel_text(image, i),
                      "1 = pixel used, 0 = left out");
    }
    mask.data()[i] = value == 1.0;
  }
  return mask;
}

io::Image image_from_mask(const Mask& mask) {
  io::Image image(mask.rows(), mask.cols());
  for (Eigen::Index i = 0; i < mask.size(); ++i) image.data()[i] = mask.data()[i] ? 1.0 : 0.0;
  return image;
}

bool any_used(const Mask& mask) {
  for (Eigen::Index i = 0; i < mask.size(); ++i)
    if (mask.data()[i]) return true;
  return false;
}

double keyword(const io::FitsReader& reader, const std::string& key, const std::string& label) {
  auto value = reader.keyword_double("DATA", key);
  if (!value) value = reader.keyword_double("PRIMARY", key);
  if (!value) throw DataError(Location{label, "DATA"}, "missing keyword " + key);
  if (!std::isfinite(*value)) {
    throw DataError(Location{label, "DATA"}, "non-finite keyword " + key, core::to_string_exact(*value));
  }
  return *value;
}

}  // namespace

void validate_dataset(const Dataset& d, const std::string& label) {
  const Location data_at{label, "DATA"};
  if (d.data.size() == 0) throw DataError(data_at, "empty image");
  require_finite(d.data, data_at);
  const Location noise_at{label, "NOISE"};
  require_same_size(d.noise, d.data, noise_at);
  for (Eigen::Index i = 0; i < d.noise.size(); ++i) {
    const double sigma = d.noise.data()[i];
    if (!std::isfinite(sigma) || !(sigma > 0)) {
      throw DataError(noise_at, "noise map must be finite and positive", pixel_text(d.noise, i),
                      "sigma > 0 at every pixel (inflate, do not zero, pixels to ignore)");
    }
  }
  // Re-checks the kernel (odd size, finite, sum 1).
  Psf::from_kernel(d.psf.kernel(), Location{label, "PSF"});
  if (d.mask) {
    if (d.mask->rows() != d.data.rows() || d.mask->cols() != d.data.cols()) {
      throw DataError(Location{label, "MASK"}, "image size differs from DATA",
                      std::to_string(d.mask->cols()) + "x" + std::to_string(d.mask->rows()),
                      size_text(d.data));
    }
    if (!any_used(*d.mask)) throw DataError(Location{label, "MASK"}, "the mask uses no pixel");
  }
  if (d.noiseless) {
    require_same_size(*d.noiseless, d.data, {label, "NOISELESS"});
    require_finite(*d.noiseless, {label, "NOISELESS"});
  }
  if (d.central_region && (d.central_region->rows() != d.data.rows() ||
                           d.central_region->cols() != d.data.cols())) {
    throw DataError(Location{label, "CENTRAL"}, "image size differs from DATA");
  }
  if (!(d.pixel_scale > 0) || !std::isfinite(d.pixel_scale)) {
    throw DataError(Location{label, "DATA"}, "PIXSCALE must be positive",
                    core::to_string_exact(d.pixel_scale), "> 0 arcsec");
  }
  if (!(d.exposure_time > 0) || !std::isfinite(d.exposure_time)) {
    throw DataError(Location{label, "DATA"}, "EXPTIME must be positive",
                    core::to_string_exact(d.exposure_time), "> 0 s");
  }
  if (!(d.z_lens > 0) || !(d.z_source > d.z_lens)) {
    throw DataError(Location{label, "DATA"}, "bad redshifts",
                    "ZLENS " + core::to_string_exact(d.z_lens) + ", ZSOURCE " + core::to_string_exact(d.z_source),
                    "0 < ZLENS < ZSOURCE");
  }
}

Dataset read_dataset(const std::string& local_path, const std::string& label_in) {
  const std::string label = label_in.empty() ? local_path : label_in;
  const io::FitsReader reader(local_path, label);
  Dataset d;
  d.data = reader.read_image("DATA");
  d.noise = reader.read_image("NOISE");
  // Size checks before the kernel check so messages name the first real problem.
  require_same_size(d.noise, d.data, {label, "NOISE"});
  d.psf = Psf::from_kernel(reader.read_image("PSF"), Location{label, "PSF"});
  if (reader.has_hdu("MASK")) {
    const io::Image mask = reader.read_image("MASK");
    require_same_size(mask, d.data, {label, "MASK"});
    d.mask = mask_from_image(mask, {label, "MASK"});
  }
  if (reader.has_hdu("NOISELESS")) d.noiseless = reader.read_image("NOISELESS");
  if (reader.has_hdu("CENTRAL")) {
    const io::Image central = reader.read_image("CENTRAL");
    require_same_size(central, d.data, {label, "CENTRAL"});
    d.central_region = mask_from_image(central, {label, "CENTRAL"});
  }
  d.pixel_scale = keyword(reader, "PIXSCALE", label);
  d.exposure_time = keyword(reader, "EXPTIME", label);
  d.z_lens = keyword(reader, "ZLENS", label);
  d.z_source = keyword(reader, "ZSOURCE", label);
  d.sky_level = reader.keyword_double("DATA", "SKY").value_or(0.0);
  validate_dataset(d, label);
  return d;
}

void write_dataset(const std::string& target, const Dataset& d, const io::Provenance& provenance) {
  validate_dataset(d, target);
  io::AtomicOutput output(target);
  {
    io::FitsWriter writer(output.temp_path(), provenance, target);
    writer.add_image("DATA", d.data, "e-/pix/s", d.pixel_scale,
                     {{"EXPTIME", d.exposure_time, "exposure time [s]"},
                      {"ZLENS", d.z_lens, "lens redshift"},
                      {"ZSOURCE", d.z_source, "source redshift"},
                      {"SKY", d.sky_level, "sky level subtracted [e-/pix/s]"}});
    writer.add_image("NOISE", d.noise, "e-/pix/s", d.pixel_scale);
    writer.add_image("PSF", d.psf.kernel(), "", d.pixel_scale);
    if (d.mask) writer.add_image("MASK", image_from_mask(*d.mask), "", d.pixel_scale,
                                 {{"MASKCONV", std::string("1 = used, 0 = left out"), "mask convention"}});
    if (d.noiseless) writer.add_image("NOISELESS", *d.noiseless, "e-/pix/s", d.pixel_scale);
    if (d.central_region) {
      writer.add_image("CENTRAL", image_from_mask(*d.central_region), "", d.pixel_scale,
                       {{"REGION", std::string("1 = central-image region, noise inflated"), "region convention"}});
    }
    writer.close();
  }
  output.commit();
}

std::string content_sha256(const Dataset& d) {
  std::string bytes;
  auto put_number = [&](double value) { bytes.append(reinterpret_cast<const char*>(&value), sizeof value); };
  auto put_image = [&](const char* name, const auto& image) {
    bytes += name;
    put_number(static_cast<double>(image.rows()));
    put_number(static_cast<double>(image.cols()));
    for (Eigen::Index k = 0; k < image.size(); ++k) put_number(static_cast<double>(image.data()[k]));
  };
  put_image("DATA", d.data);
  put_image("NOISE", d.noise);
  put_image("PSF", d.psf.kernel());
  if (d.mask) put_image("MASK", *d.mask);
  if (d.noiseless) put_image("NOISELESS", *d.noiseless);
  if (d.central_region) put_image("CENTRAL", *d.central_region);
  bytes += "KEYWORDS";
  for (double value : {d.pixel_scale, d.exposure_time, d.sky_level, d.z_lens, d.z_source}) put_number(value);
  return io::sha256_of_bytes(bytes);
}

}  // namespace sublens::imaging
