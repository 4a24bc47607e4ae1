// Parametric-source imaging likelihood on a Table 1 dataset (issue 6 item 6): one JSON object
// per line with the median seconds of one evaluation on one core, and its breakdown.
//   likelihood/ebpl_shear_cored_sersic        broken_power_law + shear, cored Sersic source
//   likelihood/ebpl_shear_cored_sersic_ring_at_sub_grid   the same with the blurring ring at
//                                             the mask's 2x2 (blurring_sub_grid 0; the default
//                                             is 1x1, PyAutoArray's blurring grid)
//   likelihood/decomposed_cored_sersic        3 cored-Sersic stars (cached at Psi = 1, scaled)
//                                             + elliptical nfw + shear, cored Sersic source
//   likelihood/ebpl_shear_subhalo_cored_sersic  the first plus an nfw_m200 subhalo (a grid cell)
//   likelihood/part/*                          the stages on the likelihood's rays (mask 2x2
//                                             + ring 1x1): deflections of the lens, the source
//                                             light, the PSF blurring (two 1-D passes, and the
//                                             2-D sums for comparison); the
//                                             elliptical NFW by its exact series (nfw_series,
//                                             its terms) and, for comparison, by the 12-15
//                                             windowed Gaussians it replaced
// Dataset: simulate's Table 1 settings (0.05" pixels, 9x9 PSF of sigma 0.05", S/N 80) with the
// image grown to hold the 3" mask; likelihood mask radius 3", 2x2 sub-grid.
// Goals (issue 6): eBPL <= 1 ms, decomposed <= 2 ms; anchor PyAutoLens ~10 ms per parametric
// likelihood.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <functional>
#include <string>
#include <vector>

#include "imaging/convolver.hpp"
#include "imaging/simulation.hpp"
#include "io/json.hpp"
#include "lensing/grid.hpp"
#include "lensing/lens_model.hpp"
#include "model/imaging_likelihood.hpp"
#include "profiles/nfw.hpp"
#include "profiles/registry.hpp"

namespace {

using namespace sublens;
using Clock = std::chrono::steady_clock;

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Median wall and CPU seconds per call (the machine is shared: the CPU time is the steadier).
struct Timing {
  double wall = 0, cpu = 0;
};

Timing median_seconds(int repeats, int iterations, const std::function<void()>& body) {
  std::vector<double> wall, cpu;
  body();  // warm caches and lazily built tables
  for (int r = 0; r < repeats; ++r) {
    const auto start = Clock::now();
    const double cpu_start = thread_cpu_seconds();
    for (int i = 0; i < iterations; ++i) body();
    cpu.push_back((thread_cpu_seconds() - cpu_start) / iterations);
    wall.push_back(std::chrono::duration<double>(Clock::now() - start).count() / iterations);
  }
  auto median = [](std::vector<double>& v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  return {median(wall), median(cpu)};
}

void report(const std::string& name, Timing t, const std::string& extra) {
  std::printf("{\"name\": \"%s\", \"median_s\": %.6g, \"median_cpu_s\": %.6g%s}\n", name.c_str(), t.wall, t.cpu,
              extra.c_str());
  std::fflush(stdout);
}

std::string field(const std::string& key, double value) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, ", \"%s\": %.6g", key.c_str(), value);
  return buffer;
}

std::vector<profiles::ProfileSpec> specs(const io::Json& array, profiles::ProfileRole role) {
  std::vector<profiles::ProfileSpec> out;
  for (std::size_t i = 0; i < array.size(); ++i) {
    out.push_back(profiles::parse_profile_spec(io::JsonNode(array[i], "bench", "profile"), role));
  }
  return out;
}

}  // namespace

int main() {
  const io::Json ebpl = io::Json::array(
      {{{"type", "broken_power_law"}, {"centre", {0.01, -0.02}}, {"q", 0.8}, {"phi", 40.0}, {"einstein_radius", 0.85},
        {"inner_slope", 0.3}, {"outer_slope", 1.1}, {"break_radius", 0.2}},
       {{"type", "shear"}, {"gamma1", 0.02}, {"gamma2", -0.01}}});
  io::Json decomposed = io::Json::array();
  const double stellar_sigma[3][3] = {{0.05, 0.9, 1.2}, {0.3, 0.85, 0.4}, {1.2, 0.8, 0.1}};  // r_e, q, I
  for (const auto& s : stellar_sigma) {
    decomposed.push_back({{"type", "cored_sersic"}, {"centre", {0.0, 0.0}}, {"q", s[1]}, {"phi", 30.0},
                          {"intensity", s[2]}, {"effective_radius", s[0]}, {"sersic_index", 1.5},
                          {"radius_break", 0.02}, {"mass_to_light", 1.0}});
  }
  decomposed.push_back({{"type", "nfw"}, {"centre", {0.0, 0.0}}, {"q", 0.85}, {"phi", 30.0}, {"kappa_s", 0.1},
                        {"scale_radius", 20.0}});
  decomposed.push_back({{"type", "shear"}, {"gamma1", 0.02}, {"gamma2", -0.01}});
  const io::Json source = io::Json::array({{{"type", "cored_sersic"}, {"centre", {0.08, -0.03}}, {"q", 0.55},
                                            {"phi", 30.0}, {"intensity", 2.0}, {"effective_radius", 0.11},
                                            {"sersic_index", 2.0}, {"radius_break", 0.01}}});

  profiles::ProfileContext context;  // z 0.2 and 2.5, Planck15 (the paper's)
  const auto mass_ebpl = specs(ebpl, profiles::ProfileRole::kMass);
  const auto mass_decomposed = specs(decomposed, profiles::ProfileRole::kMass);
  const auto light = specs(source, profiles::ProfileRole::kLight);

  io::Json lens_json = {{"schema", "sublens/model"}, {"version", 1}, {"redshifts", {{"lens", 0.2}, {"source", 2.5}}}, {"mass", ebpl}, {"source", source[0]}};
  const auto lens = lensing::LensModel::from_json(io::JsonNode(lens_json, "bench", ""));
  imaging::SimulationSettings simulation;
  simulation.size = 130;  // 6.5" wide: the 3" mask plus the PSF's blurring ring
  const imaging::Simulation mock = imaging::simulate(lens, simulation, 7);

  model::LikelihoodSettings settings;  // mask radius 3", 2x2 sub-grid
  const model::ImagingLikelihood likelihood(mock.dataset, settings);
  const std::string sizes = field("mask_pixels", static_cast<double>(likelihood.pixel_count())) +
                            field("rays", static_cast<double>(likelihood.ray_count()));

  double sink = 0;
  const Timing t_ebpl = median_seconds(15, 20, [&] { sink += likelihood.log_likelihood(context, mass_ebpl, light); });
  report("likelihood/ebpl_shear_cored_sersic", t_ebpl,
         sizes + field("goal_s", 1e-3) + field("speedup_vs_pyautolens", 10e-3 / t_ebpl.cpu));
  // The blurring ring at the mask's sub-grid (blurring_sub_grid 0, the default before it became
  // PyAutoArray's 1x1): its time, and how far the default's ln L is from it.
  model::LikelihoodSettings ring_settings = settings;
  ring_settings.blurring_sub_grid = 0;
  const model::ImagingLikelihood ring_likelihood(mock.dataset, ring_settings);
  const double ln_l = likelihood.log_likelihood(context, mass_ebpl, light);
  const double ln_l_ring = ring_likelihood.log_likelihood(context, mass_ebpl, light);
  const Timing t_ring =
      median_seconds(15, 20, [&] { sink += ring_likelihood.log_likelihood(context, mass_ebpl, light); });
  report("likelihood/ebpl_shear_cored_sersic_ring_at_sub_grid", t_ring,
         field("rays", static_cast<double>(ring_likelihood.ray_count())) +
             field("delta_ln_l_default_minus_this", ln_l - ln_l_ring) + field("ln_l", ln_l_ring) +
             field("goal_s", 1e-3));
  // A grid-search cell's call (paper 3.2.4): the macro model plus the nfw_m200 subhalo.
  io::Json ebpl_subhalo = ebpl;
  ebpl_subhalo.push_back({{"type", "nfw_m200"}, {"centre", {0.81, 0.12}}, {"m200", 5e9}});
  const auto mass_ebpl_subhalo = specs(ebpl_subhalo, profiles::ProfileRole::kMass);
  const Timing t_subhalo =
      median_seconds(15, 20, [&] { sink += likelihood.log_likelihood(context, mass_ebpl_subhalo, light); });
  report("likelihood/ebpl_shear_subhalo_cored_sersic", t_subhalo,
         sizes + field("subhalo_cpu_s", t_subhalo.cpu - t_ebpl.cpu) + field("goal_s", 1e-3));
  const Timing t_dec =
      median_seconds(15, 20, [&] { sink += likelihood.log_likelihood(context, mass_decomposed, light); });
  report("likelihood/decomposed_cored_sersic", t_dec,
         sizes + field("goal_s", 2e-3) + field("speedup_vs_pyautolens", 10e-3 / t_dec.cpu));

  // The stages on the likelihood's rays: the mask's 2x2 sub-grid and the blurring ring's 1x1.
  const imaging::Convolver convolver(likelihood.mask(), mock.dataset.psf, /*separable=*/true);
  const imaging::Convolver convolver_2d(likelihood.mask(), mock.dataset.psf);
  const lensing::ImageShape shape{mock.dataset.ny(), mock.dataset.nx(), mock.dataset.pixel_scale};
  const lensing::ImageGrid mask_grid = lensing::ImageGrid::from_pixels(shape, convolver.mask_pixels(), 2);
  const lensing::ImageGrid ring_grid = lensing::ImageGrid::from_pixels(shape, convolver.blurring_pixels(), 1);
  std::vector<double> rx(mask_grid.x(), mask_grid.x() + mask_grid.ray_count());
  std::vector<double> ry(mask_grid.y(), mask_grid.y() + mask_grid.ray_count());
  rx.insert(rx.end(), ring_grid.x(), ring_grid.x() + ring_grid.ray_count());
  ry.insert(ry.end(), ring_grid.y(), ring_grid.y() + ring_grid.ray_count());
  const std::size_t n = rx.size();
  std::vector<double> ax(n), ay(n), intensity(n);
  // The likelihood's deflection window (its farthest ray), so the NFW part is the windowed
  // decomposition the likelihood uses.
  profiles::ProfileContext windowed = context;
  for (std::size_t k = 0; k < n; ++k) {
    windowed.deflection_window = std::max(windowed.deflection_window, std::hypot(rx[k], ry[k]));
  }
  for (const auto& [name, mass] : {std::pair{std::string("ebpl_shear"), &mass_ebpl},
                                   std::pair{std::string("nfw_shear"), &mass_decomposed}}) {
    std::vector<profiles::MassProfilePtr> profiles;
    for (const auto& spec : *mass) {
      if (name == "nfw_shear" && spec.type == "cored_sersic") continue;  // cached in the likelihood
      profiles.push_back(profiles::make_mass_profile(spec, windowed));
    }
    const Timing t = median_seconds(15, 10, [&] {
      std::fill(ax.begin(), ax.end(), 0.0);
      std::fill(ay.begin(), ay.end(), 0.0);
      for (const auto& p : profiles) p->add_deflections(rx.data(), ry.data(), n, ax.data(), ay.data());
      sink += ax[n / 2];
    });
    std::string extra = field("rays", static_cast<double>(n));
    for (const auto& p : profiles) {
      if (const auto* nfw = dynamic_cast<const profiles::NfwElliptical*>(p.get())) {
        // 1 = the exact series of profiles/nfw_series.hpp, 0 = Gaussians.
        extra += field("nfw_series", nfw->uses_series() ? 1.0 : 0.0) +
                 field("nfw_series_terms", nfw->uses_series() ? nfw->series().terms() : 0.0);
      }
    }
    report("likelihood/part/deflections_" + name, t, extra);
  }
  // The elliptical NFW as before the series: Gaussians fitted inside the window (for comparison).
  {
    const auto& v = mass_decomposed[3].values;
    const double rs = v.at("scale_radius");
    const profiles::NfwElliptical gaussians(v.at("centre_x"), v.at("centre_y"), v.at("q"), v.at("phi"),
                                            v.at("kappa_s"), rs,
                                            profiles::DecompositionSettings::nfw_window(context.numerics, rs,
                                                                                        windowed.deflection_window));
    const Timing t = median_seconds(15, 10, [&] {
      std::fill(ax.begin(), ax.end(), 0.0);
      std::fill(ay.begin(), ay.end(), 0.0);
      gaussians.add_deflections(rx.data(), ry.data(), n, ax.data(), ay.data());
      sink += ax[n / 2];
    });
    report("likelihood/part/deflections_nfw_windowed_gaussians", t,
           field("rays", static_cast<double>(n)) +
               field("gaussians", static_cast<double>(gaussians.decomposition().sigmas.size())));
  }
  const auto source_profile = profiles::make_light_profile(light[0], context);
  const Timing t_source = median_seconds(15, 10, [&] {
    std::fill(intensity.begin(), intensity.end(), 0.0);
    source_profile->add_intensity(rx.data(), ry.data(), n, intensity.data());
    sink += intensity[n / 3];
  });
  report("likelihood/part/source_cored_sersic", t_source, field("rays", static_cast<double>(n)));
  std::vector<double> inside(convolver.mask_pixels().size(), 1.0), ring(convolver.blurring_pixels().size(), 0.5),
      blurred(inside.size());
  const Timing t_blur = median_seconds(15, 20, [&] {
    convolver.convolve(inside.data(), ring.data(), blurred.data());
    sink += blurred[0];
  });
  report("likelihood/part/psf_blurring", t_blur,
         field("mask_pixels", static_cast<double>(inside.size())) +
             field("blurring_pixels", static_cast<double>(ring.size())) +
             field("separable", convolver.separable() ? 1.0 : 0.0));
  const Timing t_blur_2d = median_seconds(15, 20, [&] {
    convolver_2d.convolve(inside.data(), ring.data(), blurred.data());
    sink += blurred[0];
  });
  report("likelihood/part/psf_blurring_2d_sums", t_blur_2d,
         field("kernel_taps", static_cast<double>(mock.dataset.psf.kernel().size())));
  return sink == 12345.0 ? 1 : 0;
}
