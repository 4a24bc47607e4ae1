#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "imaging/convolver.hpp"
#include "imaging/dataset.hpp"
#include "imaging/noise.hpp"
#include "imaging/psf.hpp"
#include "imaging/simulation.hpp"
#include "io/atomic_output.hpp"
#include "lensing/einstein_radius.hpp"
#include "lensing/test_profiles.hpp"
#include "support/test_support.hpp"

namespace sublens::imaging {
namespace {

using testing::IsClose;

double total(const io::Image& image) {
  double sum = 0;
  for (Eigen::Index i = 0; i < image.size(); ++i) sum += image.data()[i];
  return sum;
}

TEST(ImagingPsf, GaussianIsNormalisedOddAndCoversFourSigma) {
  struct Case {
    double sigma, pixel;
    int size;
  };
  // Table 1 (0.05" at 0.05") is 9x9; 0.03" at 0.05": ceil(2.4) = 3 -> 7x7; 0.1 at 0.05 -> 17.
  for (const Case c : {Case{0.05, 0.05, 9}, Case{0.03, 0.05, 7}, Case{0.1, 0.05, 17}}) {
    const Psf psf = Psf::gaussian({c.sigma, 4.0}, c.pixel);
    const io::Image& k = psf.kernel();
    ASSERT_EQ(k.rows(), c.size);
    ASSERT_EQ(k.cols(), c.size);
    EXPECT_GE(psf.half_size_x() * c.pixel, 4 * c.sigma - 1e-12);
    EXPECT_TRUE(IsClose(total(k), 1.0, 1e-14));
    const int m = psf.half_size_x();
    // Sampled at pixel centres: neighbours in the ratio exp(-h^2 / 2 sigma^2).
    EXPECT_TRUE(IsClose(k(m, m + 1) / k(m, m), std::exp(-0.5 * std::pow(c.pixel / c.sigma, 2)), 1e-13));
    EXPECT_TRUE(IsClose(k(m + 1, m + 1) / k(m, m), std::exp(-std::pow(c.pixel / c.sigma, 2)), 1e-13));
    EXPECT_EQ(k(0, 0), k(c.size - 1, c.size - 1));
  }
}

TEST(ImagingPsf, RejectsBadSigmaAndBadKernels) {
  EXPECT_THROW(Psf::gaussian({0.0, 4.0}, 0.05, {"s.json", "psf.sigma"}), core::InputError);
  EXPECT_THROW(Psf::gaussian({-0.1, 4.0}, 0.05), core::InputError);
  EXPECT_THROW(Psf::gaussian({std::nan(""), 4.0}, 0.05), core::InputError);
  try {
    Psf::gaussian({0.0, 4.0}, 0.05, {"s.json", "psf.sigma"});
  } catch (const core::InputError& error) {
    EXPECT_EQ(std::string(error.what()), "s.json[psf.sigma]: PSF sigma must be positive; got 0; expected sigma > 0 arcsec");
  }
  io::Image even = io::Image::Constant(4, 4, 1.0 / 16);
  EXPECT_THROW(Psf::from_kernel(even, {"d.fits", "PSF"}), core::DataError);
  io::Image unnormalised = io::Image::Constant(3, 3, 0.25);
  try {
    Psf::from_kernel(unnormalised, {"d.fits", "PSF"});
    ADD_FAILURE();
  } catch (const core::DataError& error) {
    EXPECT_NE(std::string(error.what()).find("d.fits[PSF]: PSF kernel is not normalised; got sum 2.25; expected sum 1 within 1e-06"),
              std::string::npos) << error.what();
  }
  io::Image with_nan = io::Image::Constant(3, 3, 1.0 / 9);
  with_nan(1, 2) = std::nan("");
  EXPECT_THROW(Psf::from_kernel(with_nan, {"d.fits", "PSF"}), core::DataError);
  EXPECT_NO_THROW(Psf::from_kernel(io::Image::Constant(3, 5, 1.0 / 15), {"d.fits", "PSF"}));
}

// out(y, x) = sum_k K(k) img(y - (ky - hy), x - (kx - hx)), zeros beyond the edges.
io::Image brute_force_convolution(const io::Image& image, const io::Image& kernel) {
  const int ny = static_cast<int>(image.rows()), nx = static_cast<int>(image.cols());
  const int hy = static_cast<int>(kernel.rows() / 2), hx = static_cast<int>(kernel.cols() / 2);
  io::Image out = io::Image::Zero(ny, nx);
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x)
      for (int ky = 0; ky < kernel.rows(); ++ky)
        for (int kx = 0; kx < kernel.cols(); ++kx) {
          const int sy = y - (ky - hy), sx = x - (kx - hx);
          if (sy >= 0 && sy < ny && sx >= 0 && sx < nx) out(y, x) += kernel(ky, kx) * image(sy, sx);
        }
  return out;
}

Psf random_asymmetric_psf(int ny, int nx, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  io::Image kernel(ny, nx);
  for (Eigen::Index i = 0; i < kernel.size(); ++i) kernel.data()[i] = uniform(rng);
  const double sum = total(kernel);
  for (Eigen::Index i = 0; i < kernel.size(); ++i) kernel.data()[i] /= sum;
  return Psf::from_kernel(kernel, {});
}

// An image of values uniform in [-1, 2].
io::Image random_image(int ny, int nx, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uniform(-1.0, 2.0);
  io::Image image(ny, nx);
  for (Eigen::Index i = 0; i < image.size(); ++i) image.data()[i] = uniform(rng);
  return image;
}

// An annulus of 0.1" pixels between radii inner and outer about (x, y).
Mask annulus(int ny, int nx, double outer, double inner, double x, double y) {
  Mask mask = circular_mask(ny, nx, 0.1, outer, x, y);
  const Mask hole = circular_mask(ny, nx, 0.1, inner, x, y);
  for (Eigen::Index i = 0; i < mask.size(); ++i) mask.data()[i] = mask.data()[i] && !hole.data()[i];
  return mask;
}

TEST(ImagingConvolver, BlurringRegionGivesTheFullImageConvolutionOnTheMask) {
  std::mt19937_64 rng(3);
  const int ny = 31, nx = 26;
  const io::Image image = random_image(ny, nx, rng);
  const Psf psf = random_asymmetric_psf(5, 7, rng);
  // An annulus with a hole that also touches the image's left edge.
  const Mask mask = annulus(ny, nx, 1.2, 0.4, -0.6, 0.2);
  const Convolver convolver(mask, psf);
  ASSERT_GT(convolver.blurring_pixels().size(), 0u);

  std::vector<double> inside, outside;
  for (const int p : convolver.mask_pixels()) inside.push_back(image.data()[p]);
  for (const int p : convolver.blurring_pixels()) outside.push_back(image.data()[p]);
  const auto result = convolver.convolve(inside, outside);
  const io::Image truth = brute_force_convolution(image, psf.kernel());
  for (std::size_t i = 0; i < result.size(); ++i) {
    EXPECT_TRUE(IsClose(result[i], truth.data()[convolver.mask_pixels()[i]], 1e-13, 1e-14)) << i;
  }
  // Without the blurring values: the convolution of the image zeroed outside the mask.
  io::Image masked_only = image;
  for (Eigen::Index i = 0; i < image.size(); ++i) if (!mask.data()[i]) masked_only.data()[i] = 0;
  const io::Image truth_masked = brute_force_convolution(masked_only, psf.kernel());
  std::vector<double> out(inside.size());
  convolver.convolve(inside.data(), nullptr, out.data());
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_TRUE(IsClose(out[i], truth_masked.data()[convolver.mask_pixels()[i]], 1e-13, 1e-14));
  }
  // The blurring region is exactly what the result needs: any pixel outside mask + blurring
  // is beyond the kernel's reach of every mask pixel.
  const Mask blurring = convolver.blurring_mask();
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      if (mask(y, x) || blurring(y, x)) continue;
      for (const int p : convolver.mask_pixels()) {
        ASSERT_TRUE(std::abs(p / nx - y) > 2 || std::abs(p % nx - x) > 3);
      }
    }
}

TEST(ImagingConvolver, SeparableKernelByTwoPassesEqualsTheFullConvolution) {
  std::mt19937_64 rng(11);
  const int ny = 40, nx = 37;
  const io::Image image = random_image(ny, nx, rng);
  // An annulus off centre (ragged runs, rows of different extents) and an elongated kernel.
  const Mask mask = annulus(ny, nx, 1.5, 0.5, 0.2, -0.3);
  GaussianPsfSettings settings;
  settings.sigma_arcsec = 0.12;
  const Psf gaussian = Psf::gaussian(settings, 0.1);
  // An asymmetric outer product (flipping matters) as well as the Gaussian.
  io::Image product(3, 5);
  const double column[3] = {0.2, 0.5, 0.3}, row[5] = {0.1, 0.4, 0.2, 0.25, 0.05};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 5; ++b) product(a, b) = column[a] * row[b];
  for (const Psf& psf : {gaussian, Psf::from_kernel(product, {})}) {
    const Convolver two_d(mask, psf), separable(mask, psf, true);
    EXPECT_FALSE(two_d.separable());
    ASSERT_TRUE(separable.separable());
    std::vector<double> inside, outside;
    for (const int p : separable.mask_pixels()) inside.push_back(image.data()[p]);
    for (const int p : separable.blurring_pixels()) outside.push_back(image.data()[p]);
    const auto fast = separable.convolve(inside, outside);
    const auto slow = two_d.convolve(inside, outside);
    const io::Image truth = brute_force_convolution(image, psf.kernel());
    for (std::size_t i = 0; i < fast.size(); ++i) {
      EXPECT_TRUE(IsClose(fast[i], truth.data()[separable.mask_pixels()[i]], 1e-13, 1e-14)) << i;
      EXPECT_TRUE(IsClose(fast[i], slow[i], 1e-14, 1e-15)) << i;
    }
  }
  // A kernel that is not an outer product keeps the 2-D sums.
  EXPECT_FALSE(Convolver(mask, random_asymmetric_psf(5, 5, rng), true).separable());
}

TEST(ImagingConvolver, PointSourceGivesTheKernelUnflipped) {
  std::mt19937_64 rng(5);
  const Psf psf = random_asymmetric_psf(3, 5, rng);
  io::Image delta = io::Image::Zero(9, 11);
  delta(4, 5) = 1.0;
  const io::Image out = convolve_image(delta, psf);
  for (int ky = 0; ky < 3; ++ky)
    for (int kx = 0; kx < 5; ++kx) EXPECT_DOUBLE_EQ(out(4 + ky - 1, 5 + kx - 2), psf.kernel()(ky, kx));
  EXPECT_TRUE(IsClose(total(out), 1.0, 1e-14));
}

TEST(ImagingNoise, PoissonStatisticsAndSeedDeterminism) {
  NoiseSettings settings;
  settings.exposure_time_s = 100;
  settings.sky_e_per_pix_per_s = 0.1;
  const double rate = 0.5, lambda = (rate + 0.1) * 100;  // 60 counts
  const io::Image image = io::Image::Constant(200, 200, rate);
  const NoisyImage noisy = add_poisson_noise(image, settings, 42);
  const double n = static_cast<double>(image.size());
  double mean = 0, sq = 0, noise_sq = 0;
  for (Eigen::Index i = 0; i < image.size(); ++i) {
    mean += noisy.data.data()[i];
    noise_sq += noisy.noise.data()[i] * noisy.noise.data()[i];
  }
  mean /= n;
  for (Eigen::Index i = 0; i < image.size(); ++i) sq += std::pow(noisy.data.data()[i] - mean, 2);
  const double variance = sq / (n - 1), expected_variance = lambda / 1e4;
  // Sky subtracted: mean rate 0.5; within 5 standard errors.
  EXPECT_NEAR(mean, rate, 5 * std::sqrt(expected_variance / n));
  // Sample variance of a Poisson variable: relative standard error ~ sqrt((2 + 1/lambda) / n).
  EXPECT_NEAR(variance / expected_variance, 1.0, 5 * std::sqrt((2.0 + 1.0 / lambda) / n));
  // Noise map from the noisy counts: sigma^2 = N / t^2, whose mean is lambda / t^2.
  EXPECT_NEAR(noise_sq / n / expected_variance, 1.0, 5 * std::sqrt(1.0 / (lambda * n)));
  // Counts are integers.
  const double counts = (noisy.data(7, 9) + 0.1) * 100;
  EXPECT_NEAR(counts, std::round(counts), 1e-9);

  const NoisyImage again = add_poisson_noise(image, settings, 42);
  const NoisyImage other = add_poisson_noise(image, settings, 43);
  EXPECT_TRUE((again.data == noisy.data).all());
  EXPECT_TRUE((again.noise == noisy.noise).all());
  EXPECT_FALSE((other.data == noisy.data).all());

  settings.noise_map_from = NoiseMapFrom::kExpectedCounts;
  const NoisyImage expected = add_poisson_noise(image, settings, 42);
  EXPECT_TRUE(IsClose(expected.noise(3, 4), std::sqrt(lambda) / 100, 1e-15));
  EXPECT_TRUE((expected.data == noisy.data).all());
}

TEST(ImagingNoise, SignalToNoiseInverts) {
  NoiseSettings settings;  // Table 1: 8000 s, sky 0.1
  const double peak = intensity_for_signal_to_noise(80, settings);
  EXPECT_TRUE(IsClose(pixel_signal_to_noise(peak, settings), 80, 1e-13));
  // By hand: I = (6400 + sqrt(6400^2 + 4 * 8000 * 6400 * 0.1)) / 16000.
  EXPECT_TRUE(IsClose(peak, (6400 + std::sqrt(6400.0 * 6400 + 4 * 8000 * 6400 * 0.1)) / 16000, 1e-15));
}

Dataset small_dataset() {
  Dataset d;
  d.data = io::Image::Random(6, 8);
  d.noise = io::Image::Constant(6, 8, 0.01);
  d.noise(2, 3) = 0.5;
  d.psf = Psf::gaussian({0.05, 4.0}, 0.05);
  d.mask = circular_mask(6, 8, 0.05, 0.12);
  d.noiseless = io::Image::Constant(6, 8, 0.25);
  d.central_region = circular_mask(6, 8, 0.05, 0.03);
  d.pixel_scale = 0.05;
  d.exposure_time = 8000;
  d.sky_level = 0.1;
  d.z_lens = 0.2;
  d.z_source = 2.5;
  return d;
}

TEST(ImagingDataset, RoundTrip) {
  testing::ScratchDir dir;
  const Dataset d = small_dataset();
  write_dataset(dir.file("d.fits"), d, io::Provenance::for_tool("imaging-test", 0, nullptr));
  const Dataset back = read_dataset(dir.file("d.fits"), "d.fits");
  EXPECT_TRUE((back.data == d.data).all());
  EXPECT_TRUE((back.noise == d.noise).all());
  EXPECT_TRUE((back.psf.kernel() == d.psf.kernel()).all());
  ASSERT_TRUE(back.mask && back.noiseless && back.central_region);
  EXPECT_TRUE((*back.mask == *d.mask).all());
  EXPECT_TRUE((*back.central_region == *d.central_region).all());
  EXPECT_TRUE((*back.noiseless == *d.noiseless).all());
  EXPECT_EQ(back.pixel_scale, 0.05);
  EXPECT_EQ(back.exposure_time, 8000);
  EXPECT_EQ(back.sky_level, 0.1);
  EXPECT_EQ(back.z_lens, 0.2);
  EXPECT_EQ(back.z_source, 2.5);
}

TEST(ImagingDataset, ContentHashIgnoresTheHeadersProvenanceButNotOnePixel) {
  // Two files of the same dataset written with different provenance (another git commit, another
  // command line) differ as files but are the same dataset to the fits' reuse and checks.
  testing::ScratchDir dir;
  const Dataset d = small_dataset();
  io::Provenance first = io::Provenance::for_tool("imaging-test", 0, nullptr), second = first;
  second.git_commit = "0000000000ff-dirty";
  second.command_line = "simulate --seed 2";
  write_dataset(dir.file("a.fits"), d, first);
  write_dataset(dir.file("b.fits"), d, second);
  ASSERT_NE(io::sha256_of_file(dir.file("a.fits")), io::sha256_of_file(dir.file("b.fits")));
  const std::string hash = content_sha256(read_dataset(dir.file("a.fits"), "a.fits"));
  EXPECT_EQ(hash.size(), 64u);
  EXPECT_EQ(hash, content_sha256(read_dataset(dir.file("b.fits"), "b.fits")));
  EXPECT_EQ(hash, content_sha256(d));
  // One pixel, one noise value, the mask, a keyword or a missing HDU make another dataset.
  Dataset changed = d;
  changed.data(1, 1) += 1e-12;
  EXPECT_NE(content_sha256(changed), hash);
  changed = d;
  changed.noise(0, 0) *= 2;
  EXPECT_NE(content_sha256(changed), hash);
  changed = d;
  (*changed.mask)(0, 0) = !(*changed.mask)(0, 0);
  EXPECT_NE(content_sha256(changed), hash);
  changed = d;
  changed.z_source = 2.0;
  EXPECT_NE(content_sha256(changed), hash);
  changed = d;
  changed.noiseless.reset();
  EXPECT_NE(content_sha256(changed), hash);
}

// Writes a dataset file bypassing write_dataset's checks, then expects read_dataset to fail
// with a message containing `expected`.
void expect_bad(const std::function<void(io::FitsWriter&, Dataset&)>& write, const std::string& expected) {
  testing::ScratchDir dir;
  Dataset d = small_dataset();
  {
    io::FitsWriter writer(dir.file("bad.fits"), io::Provenance{});
    write(writer, d);
    writer.close();
  }
  try {
    read_dataset(dir.file("bad.fits"), "bad.fits");
    ADD_FAILURE() << "no error; expected " << expected;
  } catch (const core::DataError& error) {
    EXPECT_NE(std::string(error.what()).find(expected), std::string::npos) << error.what();
  }
}

const std::vector<io::FitsKeyword> kKeywords = {
    {"EXPTIME", 8000.0, ""}, {"ZLENS", 0.2, ""}, {"ZSOURCE", 2.5, ""}};

TEST(ImagingDataset, BadFilesNameTheFileAndHdu) {
  expect_bad([](io::FitsWriter& w, Dataset& d) {
    w.add_image("DATA", d.data, "", 0.05, kKeywords);
    w.add_image("PSF", d.psf.kernel(), "", 0.05);
  }, "bad.fits[NOISE]: no such HDU");
  expect_bad([](io::FitsWriter& w, Dataset& d) {
    w.add_image("DATA", d.data, "", 0.05, kKeywords);
    w.add_image("NOISE", d.noise, "", 0.05);
  }, "bad.fits[PSF]: no such HDU");
  expect_bad([](io::FitsWriter& w, Dataset& d) {
    d.noise(1, 4) = 0.0;
    w.add_image("DATA", d.data, "", 0.05, kKeywords);
    w.add_image("NOISE", d.noise, "", 0.05);
    w.add_image("PSF", d.psf.kernel(), "", 0.05);
  }, "bad.fits[NOISE]: noise map must be finite and positive; got 0 at pixel (4, 1)");
  expect_bad([](io::FitsWriter& w, Dataset& d) {
    d.noise(0, 0) = std::nan("");
    w.add_image("DATA", d.data, "", 0.05, kKeywords);
    w.add_image("NOISE", d.noise, "", 0.05);
    w.add_image("PSF", d.psf.kernel(), "", 0.05);
  }, "bad.fits[NOISE]: noise map must be finite and positive; got nan");
  expect_bad([](io::FitsWriter& w, Dataset& d) {
    d.data(0, 1) = std::nan("");
    w.add_image("DATA", d.data, "", 0.05, kKeywords);
    w.add_image("NOISE", d.noise, "", 0.05);
    w.add_image("PSF", d.psf.kernel(), "", 0.05);
  }, "bad.fits[DATA]: non-finite pixel value");
  expect_bad([](io::FitsWriter& w, Dataset& d) {
    w.add_image("DATA", d.data, "", 0.05, kKeywords);
    w.add_image("NOISE", d.noise, "", 0.05);
    w.add_image("PSF", io::Image::Constant(4, 4, 1.0 / 16), "", 0.05);
  }, "bad.fits[PSF]: PSF kernel must have an odd size");
  expect_bad([](io::FitsWriter& w, Dataset& d) {
    w.add_image("DATA", d.data, "", 0.05, kKeywords);
    w.add_image("NOISE", d.noise, "", 0.05);
    w.add_image("PSF", io::Image::Constant(3, 3, 0.5), "", 0.05);
  }, "bad.fits[PSF]: PSF kernel is not normalised");
  expect_bad([](io::FitsWriter& w, Dataset& d) {
    w.add_image("DATA", d.data, "", 0.05, kKeywords);
    w.add_image("NOISE", io::Image::Constant(5, 8, 1.0), "", 0.05);
    w.add_image("PSF", d.psf.kernel(), "", 0.05);
  }, "bad.fits[NOISE]: image size differs from DATA; got 8x5; expected 8x6");
  expect_bad([](io::FitsWriter& w, Dataset& d) {
    w.add_image("DATA", d.data, "", 0.05, {{"ZLENS", 0.2, ""}, {"ZSOURCE", 2.5, ""}});
    w.add_image("NOISE", d.noise, "", 0.05);
    w.add_image("PSF", d.psf.kernel(), "", 0.05);
  }, "bad.fits[DATA]: missing keyword EXPTIME");
  expect_bad([](io::FitsWriter& w, Dataset& d) {
    w.add_image("DATA", d.data, "", 0.05, kKeywords);
    w.add_image("NOISE", d.noise, "", 0.05);
    w.add_image("PSF", d.psf.kernel(), "", 0.05);
    w.add_image("MASK", io::Image::Constant(6, 8, 0.5), "", 0.05);
  }, "bad.fits[MASK]: mask values must be 0 or 1");
}

TEST(ImagingDataset, WriterRefusesAnInvalidDatasetAndLeavesNoFile) {
  testing::ScratchDir dir;
  Dataset d = small_dataset();
  d.noise(0, 0) = 0;
  EXPECT_THROW(write_dataset(dir.file("d.fits"), d, io::Provenance{}), core::DataError);
  EXPECT_FALSE(std::filesystem::exists(dir.file("d.fits")));
}

SimulationSettings small_settings() {
  SimulationSettings s;
  s.pixel_scale = 0.1;  // coarser than Table 1 to keep the test fast
  s.sub_grid = 2;
  s.min_half_width = 1.0;
  s.search_half_width = 3.0;
  s.psf.sigma_arcsec = 0.1;
  return s;
}

TEST(ImagingSimulation, ReachesThePeakSignalToNoiseAndDownWeightsTheCentre) {
  const double b = 0.9;
  const auto model = lensing::LensModel::from_profiles(
      {}, {std::make_shared<testing::TestSis>(b)},
      {std::make_shared<testing::TestGaussianLight>(2.0, 0.08, 0.08, -0.03)});
  const SimulationSettings settings = small_settings();
  const Simulation sim = simulate(model, settings, 7);
  const Dataset& d = sim.dataset;
  ASSERT_TRUE(d.noiseless && d.central_region);
  // Expected-count S/N of the brightest noiseless pixel is 80, computed independently here.
  double peak = 0;
  Eigen::Index at = 0;
  for (Eigen::Index i = 0; i < d.noiseless->size(); ++i)
    if (d.noiseless->data()[i] > peak) peak = d.noiseless->data()[at = i];
  EXPECT_TRUE(IsClose(peak * 8000 / std::sqrt((peak + 0.1) * 8000), 80.0, 1e-10));
  EXPECT_TRUE(IsClose(sim.truth["peak"]["snr_expected"].get<double>(), 80.0, 1e-10));
  // Realised S/N: one Poisson draw, within 5 sigma of 80 (sigma of the ratio ~ 1).
  EXPECT_NEAR(d.data.data()[at] / d.noise.data()[at], 80.0, 5.0);
  // The SIS Einstein radius and the central region: 0.3 b about the lens centre.
  EXPECT_TRUE(IsClose(sim.truth["einstein_radius"]["value"].get<double>(), b, 1e-7));
  int central = 0;
  for (int iy = 0; iy < d.ny(); ++iy)
    for (int ix = 0; ix < d.nx(); ++ix) {
      const double r = std::hypot(io::pixel_offset(ix, d.nx(), 0.1), io::pixel_offset(iy, d.ny(), 0.1));
      EXPECT_EQ((*d.central_region)(iy, ix), r <= 0.3 * b) << ix << " " << iy;
      if ((*d.central_region)(iy, ix)) {
        ++central;
        EXPECT_GT(d.noise(iy, ix), 1e3 * std::sqrt(0.1 * 8000) / 8000);
      }
    }
  EXPECT_GT(central, 0);
  EXPECT_EQ(sim.truth["central_image"]["pixels"].get<int>(), central);
  // Even square field holding the arcs with margin; the Einstein ring at 0.9" fits.
  EXPECT_EQ(d.nx(), d.ny());
  EXPECT_EQ(d.nx() % 2, 0);
  EXPECT_GE(0.5 * d.nx() * 0.1, sim.truth["image"]["farthest_arc"].get<double>() + settings.margin - 1e-9);
  EXPECT_GT(sim.truth["image"]["farthest_arc"].get<double>(), b);
  // Same seed, same data.
  const Simulation again = simulate(model, settings, 7);
  EXPECT_TRUE((again.dataset.data == d.data).all());
  // The noiseless image is linear in the source: a twice brighter source gives the same
  // scaled image (S/N fixes the peak).
  const auto brighter = model.with_source_scaled(2.0);
  const Simulation scaled = simulate(brighter, settings, 7);
  EXPECT_TRUE(IsClose(scaled.truth["source_scale_factor"].get<double>() * 2.0,
                      sim.truth["source_scale_factor"].get<double>(), 1e-12));
  ASSERT_TRUE(scaled.dataset.noiseless && sim.dataset.noiseless);
  const io::Image& scaled_image = *scaled.dataset.noiseless;
  const io::Image& image = *sim.dataset.noiseless;
  ASSERT_EQ(scaled_image.size(), image.size());
  EXPECT_GT(image.maxCoeff(), 0);
  for (Eigen::Index i = 0; i < image.size(); ++i)
    ASSERT_TRUE(IsClose(scaled_image.data()[i], image.data()[i], 1e-12, 1e-12 * image.maxCoeff())) << i;
}

TEST(ImagingSimulation, PeakSnrZeroKeepsTheSourceAndNoiselessMatchesDirectSum) {
  // No lens: the noiseless image is the PSF-blurred, sub-gridded source itself.
  const auto model = lensing::LensModel::from_profiles(
      {}, {}, {std::make_shared<testing::TestGaussianLight>(1.0, 0.3)});
  SimulationSettings settings = small_settings();
  settings.peak_snr = 0;
  settings.size = 12;
  settings.sub_grid = 1;
  const Simulation sim = simulate(model, settings, 1);
  const io::Image& image = *sim.dataset.noiseless;
  const io::Image& k = sim.dataset.psf.kernel();
  const int m = static_cast<int>(k.rows() / 2);
  // Direct sum at pixel (3, 5): sum_k K(k) I(x - dx_k), source sampled beyond the field too.
  const int ix = 3, iy = 5;
  double expected = 0;
  for (int ky = 0; ky < k.rows(); ++ky)
    for (int kx = 0; kx < k.cols(); ++kx) {
      const double x = io::pixel_offset(ix - (kx - m), 12, 0.1), y = io::pixel_offset(iy - (ky - m), 12, 0.1);
      expected += k(ky, kx) * std::exp(-(x * x + y * y) / (2 * 0.09));
    }
  EXPECT_TRUE(IsClose(image(iy, ix), expected, 1e-13));
  EXPECT_EQ(sim.truth["source_scale_factor"].get<double>(), 1.0);
  EXPECT_TRUE(sim.truth["einstein_radius"]["value"].is_null());
  EXPECT_EQ(sim.truth["central_image"]["pixels"].get<int>(), 0);
}

TEST(ImagingSimulation, SettingsValidationNamesTheKey) {
  SimulationSettings settings;
  settings.psf.sigma_arcsec = -1;
  try {
    settings.validate("t.json");
    ADD_FAILURE();
  } catch (const core::InputError& error) {
    EXPECT_EQ(std::string(error.what()), "t.json[psf.sigma]: must be positive; got -1; expected > 0 arcsec");
  }
  const io::JsonDocument document = io::parse_json(
      R"({"schema": "sublens/simulate-settings", "version": 1, "noise": {"exposure": 5}})", "t.json");
  try {
    SimulationSettings::from_json(io::JsonNode(document));
    ADD_FAILURE();
  } catch (const core::DataError& error) {
    EXPECT_NE(std::string(error.what()).find("t.json[noise.exposure]: unknown key"), std::string::npos);
  }
}

TEST(ImagingSimulation, InjectedSubhaloesAreTheTruthsNamedSubhaloNearestFirstWhenAsked) {
  // The macro model's nfw (the decomposed lens's halo) is no subhalo; a second subhalo from
  // an extra --lens file is, and the nearest one to a point is the one checked there.
  const io::JsonDocument document = io::parse_json(R"({"schema": "sublens/simulation-truth", "version": 1,
      "model": {"mass": [{"type": "nfw_m200", "name": "halo", "centre": [0, 0], "m200": 1e13},
                         {"type": "nfw_m200", "name": "subhalo", "centre": [0.81, 0.12], "m200": 5e9},
                         {"type": "sersic", "name": "subhalo_light", "centre": [0, 0]},
                         {"type": "nfw_m200", "name": "subhalo2", "centre": [-0.5, 0.4], "m200": 1e9}]}})",
                                                   "truth.json");
  const auto found = injected_subhaloes(io::JsonNode(document));
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0].name, "subhalo");
  EXPECT_DOUBLE_EQ(found[0].centre_x, 0.81);
  EXPECT_DOUBLE_EQ(found[0].m200, 5e9);
  EXPECT_EQ(found[1].name, "subhalo2");
  EXPECT_EQ(nearest_injected_subhalo(io::JsonNode(document), 0.7, 0.1)->name, "subhalo");
  EXPECT_EQ(nearest_injected_subhalo(io::JsonNode(document), -0.4, 0.3)->name, "subhalo2");
  const io::JsonDocument smooth = io::parse_json(
      R"({"schema": "sublens/simulation-truth", "version": 1, "model": {"mass": [{"type": "broken_power_law"}]}})",
      "truth.json");
  EXPECT_TRUE(injected_subhaloes(io::JsonNode(smooth)).empty());
  EXPECT_FALSE(nearest_injected_subhalo(io::JsonNode(smooth), 0, 0).has_value());
  const io::JsonDocument bad = io::parse_json(
      R"({"schema": "sublens/simulation-truth", "version": 1,
          "model": {"mass": [{"type": "nfw_m200", "name": "subhalo", "centre": [1], "m200": 1e9}]}})",
      "truth.json");
  try {
    injected_subhaloes(io::JsonNode(bad));
    ADD_FAILURE();
  } catch (const core::DataError& error) {
    EXPECT_NE(std::string(error.what()).find("truth.json[model.mass[0].centre]: centre must be [x, y]"),
              std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace sublens::imaging
