// Benchmark: one pixelised log-evidence evaluation on a Table 1-size problem (He et al.
// 2022: mask radius 3" at 0.05" pixels -> ~11k pixels, 4x4 inversion sub-grid, ~1000 source
// pixels from a 36x36 magnification grid, 7x7 Gaussian PSF of sigma 0.05"). The lens is an
// analytic SIS written here (theta_E = 1.0"), so tracing is measured separately. Prints one
// JSON object per line: the stage medians [ms] for each solver and interpolation, and the
// ratio to the 10 ms goal ("same_tracing": the same traced points every call, steps 1-5
// reused; the other lines time them). The last lines time the whole model::PixelisedLikelihood call
// (the sampler's unit of work) on a simulated dataset with an eBPL + shear lens: tracing
// the sub-pixels and mesh centres through the real profiles, then the inversion.
#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include "imaging/simulation.hpp"
#include "inversion/pixelisation.hpp"
#include "lensing/lens_model.hpp"
#include "model/parameterisation.hpp"
#include "model/pixelised_likelihood.hpp"
#include "model/positions.hpp"
#include "inversion/problem.hpp"
#include "inversion/solve.hpp"

namespace inv = sublens::inversion;

namespace {

constexpr double kEinsteinRadius = 1.0;  // arcsec
constexpr int kRepeats = 15;

void trace_sis(const std::vector<double>& x, const std::vector<double>& y, std::vector<double>& bx,
               std::vector<double>& by, double einstein_radius) {
  bx.resize(x.size());
  by.resize(y.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    // Centred off the grid's symmetry point: a centred SIS maps pairs of symmetric grid
    // points onto one source position (coincident centres).
    const double dx = x[i] - 0.0123, dy = y[i] + 0.0217;
    const double r = std::max(std::hypot(dx, dy), 1e-12);
    bx[i] = x[i] - einstein_radius * dx / r;
    by[i] = y[i] - einstein_radius * dy / r;
  }
}

double source_brightness(double x, double y) {
  const double dx = x - 0.05, dy = y + 0.03;
  return 2.0 * std::exp(-0.5 * (dx * dx / 0.04 + dy * dy / 0.01));
}

// This thread's CPU time [ms]: the machine is shared, wall time would time the scheduler.
double cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

inv::InversionProblem make_problem(inv::InversionSettings settings) {
  const int side = 140;
  const double scale = 0.05;
  inv::ImagePlane image;
  image.nx = image.ny = side;
  image.pixel_scale = scale;
  image.masked_pixels = inv::circular_mask(side, side, scale, 3.0);
  image.psf_nx = image.psf_ny = 7;
  image.psf.resize(49);
  double total = 0;
  for (int j = 0; j < 7; ++j)
    for (int i = 0; i < 7; ++i) {
      const double dx = (i - 3) * scale, dy = (j - 3) * scale;
      total += image.psf[j * 7 + i] = std::exp(-0.5 * (dx * dx + dy * dy) / (0.05 * 0.05));
    }
  for (double& v : image.psf) v /= total;
  const std::size_t n = image.masked_pixels.size();
  image.data.assign(n, 0.0);
  image.noise.assign(n, 0.05);
  // Data: the unblurred lensed source at the pixel centres plus noise (the bench needs a
  // realistic, not an exact, problem).
  inv::InversionProblem geometry(image, settings);
  std::vector<double> bx, by;
  trace_sis(geometry.pixel_x(), geometry.pixel_y(), bx, by, kEinsteinRadius);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 0.05);
  for (std::size_t i = 0; i < n; ++i) image.data[i] = source_brightness(bx[i], by[i]) + normal(rng);
  return inv::InversionProblem(image, settings);
}

void run(const std::string& name, inv::InversionSettings settings) {
  const inv::InversionProblem problem = make_problem(settings);
  std::vector<double> sx, sy, cx, cy;
  const inv::Points grid = inv::magnification_grid(problem, 36, 36);
  std::vector<double> trace_ms;
  inv::Points centres;
  for (int r = 0; r < kRepeats; ++r) {
    const double t0 = cpu_ms();
    trace_sis(problem.sub_pixel_x(), problem.sub_pixel_y(), sx, sy, kEinsteinRadius);
    trace_sis(grid.x, grid.y, centres.x, centres.y, kEinsteinRadius);
    trace_ms.push_back(cpu_ms() - t0);
  }
  inv::InversionWorkspace workspace;
  const auto regularisation = inv::Regularisation::constant(1.0);
  std::vector<inv::StageTimes> times;
  inv::InversionResult result;
  for (int r = 0; r < kRepeats + 2; ++r) {
    result = inv::solve(problem, sx.data(), sy.data(), centres, regularisation, &workspace);
    if (r >= 2) times.push_back(result.times);  // the first calls warm the caches
  }
  auto stage = [&](double inv::StageTimes::*field) {
    std::vector<double> v;
    for (const auto& t : times) v.push_back(t.*field);
    return median(v);
  };
  const double total = stage(&inv::StageTimes::total);
  // Sizes of M, B and the fill of F (the pattern of B^T B: pairs of source pixels sharing a
  // B row), which decide the costs of blurring, curvature and factorisation.
  const inv::MappingOperators ops = inv::mapping_operators(problem, sx.data(), sy.data(), centres);
  const int s_count = centres.size();
  std::vector<char> coupled(static_cast<std::size_t>(s_count) * s_count, 0);
  for (int i = 0; i < ops.blurred.rows(); ++i)
    for (int p = ops.blurred.start[i]; p < ops.blurred.start[i + 1]; ++p)
      for (int q = ops.blurred.start[i]; q < ops.blurred.start[i + 1]; ++q)
        coupled[static_cast<std::size_t>(ops.blurred.index[p]) * s_count + ops.blurred.index[q]] = 1;
  long f_nonzeros = 0;
  for (char c : coupled) f_nonzeros += c;
  std::printf(
      "{\"name\":\"inversion/%s\",\"pixels\":%d,\"sub_pixels\":%d,\"source_pixels\":%d,"
      "\"nnz_mapping\":%zu,\"nnz_blurred\":%zu,\"curvature_density\":%.4f,"
      "\"repeats\":%d,\"median_ms\":{\"tracing_sis\":%.3f,\"relocation\":%.3f,\"mesh\":%.3f,"
      "\"mapping\":%.3f,\"blurring\":%.3f,\"curvature\":%.3f,\"regularisation\":%.3f,"
      "\"factorisation\":%.3f,\"determinants\":%.3f,\"evidence\":%.3f,\"total\":%.3f},"
      "\"ratio_to_goal_10ms\":%.3f,\"log_evidence\":%.9f}\n",
      name.c_str(), problem.pixel_count(), problem.sub_pixel_count(), centres.size(), ops.mapping.index.size(),
      ops.blurred.index.size(), static_cast<double>(f_nonzeros) / (static_cast<double>(s_count) * s_count), kRepeats,
      median(trace_ms), stage(&inv::StageTimes::relocation), stage(&inv::StageTimes::mesh),
      stage(&inv::StageTimes::mapping), stage(&inv::StageTimes::blurring),
      stage(&inv::StageTimes::curvature), stage(&inv::StageTimes::regularisation),
      stage(&inv::StageTimes::factorisation), stage(&inv::StageTimes::determinants),
      stage(&inv::StageTimes::evidence), total, total / 10.0, result.log_evidence);
  std::fflush(stdout);
}

}  // namespace

// Brightness-based centres (weighted KMeans of the ~11k pixels into 1000 clusters): a
// per-call cost whenever the pixelisation parameters are free (PyAutoLens search [3]).
void run_kmeans() {
  const inv::InversionProblem problem = make_problem({});
  const std::vector<double> adapt = inv::adapt_image_with_floor(problem.image().data);
  inv::BrightnessSettings settings;
  settings.pixels = 1000;
  settings.weight_floor = 0.2;
  settings.weight_power = 1.0;
  std::vector<double> ms;
  for (int r = 0; r < 5; ++r) {
    const double t0 = cpu_ms();
    const inv::Points c = inv::brightness_centres(problem, adapt, settings);
    ms.push_back(cpu_ms() - t0);
    if (c.size() != settings.pixels) std::abort();
  }
  std::printf("{\"name\":\"inversion/kmeans_brightness_centres\",\"pixels\":%d,\"clusters\":%d,"
              "\"iterations\":%d,\"repeats\":5,\"median_ms\":{\"total\":%.3f}}\n",
              problem.pixel_count(), settings.pixels, settings.iterations, median(ms));
  std::fflush(stdout);
}

// The Table 1-like mock both likelihood lines fit: 0.05" pixels, eBPL + shear lens, cored Sersic.
sublens::imaging::Simulation table1_mock() {
  using namespace sublens;
  const char* lens_text = R"({"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.2, "source": 2.5},
    "mass": [{"type": "broken_power_law", "centre": [0.01, -0.02], "q": 0.8, "phi": 40, "einstein_radius": 1.0,
              "inner_slope": 0.3, "outer_slope": 1.0, "break_radius": 0.1},
             {"type": "shear", "gamma1": 0.02, "gamma2": -0.01}],
    "source": {"type": "cored_sersic", "centre": [0.08, -0.03], "q": 0.55, "phi": 30, "intensity": 2.0,
               "effective_radius": 0.15, "sersic_index": 1.5, "radius_break": 0.01}})";
  const auto lens_document = io::parse_json(lens_text, "bench:lens");
  imaging::SimulationSettings simulation;
  simulation.size = 124;
  const imaging::Simulation mock =
      imaging::simulate(lensing::LensModel::from_json(io::JsonNode(lens_document)), simulation, 5);
  return mock;
}

// A pixelised fit model (JSON text) and its likelihood on a mock, with the 3" mask of Table 1.
struct PixelisedFitOnMock {
  PixelisedFitOnMock(const sublens::imaging::Simulation& mock, const std::string& fit_text)
      : model(sublens::model::ModelParameterisation::from_json(
            sublens::io::JsonNode(sublens::io::parse_json(fit_text, "bench:fit")))),
        likelihood(mock.dataset, model, mask_radius_3()) {}
  static sublens::model::LikelihoodSettings mask_radius_3() {
    sublens::model::LikelihoodSettings settings;
    settings.mask_radius = 3.0;
    return settings;
  }
  sublens::model::ModelParameterisation model;
  sublens::model::PixelisedLikelihood likelihood;
};

// One full PixelisedLikelihood::log_likelihood call on a Table 1-like simulation: 0.05"
// pixels, mask radius 3", 4x4 inversion sub-grid, 36x36 magnification mesh (~1000 source
// pixels), eBPL + shear lens, constant regularisation. Tracing is timed apart by the same
// profile calls the likelihood makes.
void run_likelihood(const char* interpolation, bool fixed_mass = false) {
  using namespace sublens;
  const sublens::imaging::Simulation mock = table1_mock();
  const std::string fit_text = std::string(R"({"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.2, "source": 2.5},
    "mass": [{"type": "broken_power_law", "centre": [0.01, -0.02], "q": 0.8, "phi": 40,
              "einstein_radius": {"uniform": [0.5, 1.5]}, "inner_slope": 0.3, "outer_slope": 1.0, "break_radius": 0.1},
             {"type": "shear", "gamma1": 0.02, "gamma2": -0.01}],
    "source": {"type": "pixelised", "mesh": "magnification", "mesh_shape": [36, 36], "interpolation": ")") +
                               interpolation + R"(", "regularisation": {"type": "constant", "coefficient": 1.0}}})";
  const PixelisedFitOnMock fit(mock, fit_text);
  const auto& model = fit.model;
  const auto& likelihood = fit.likelihood;
  const auto& problem = likelihood.problem();
  const int sub = problem.sub_pixel_count();
  std::vector<double> call_ms, trace_ms;
  std::vector<inv::StageTimes> stages;
  inv::TiledCholeskyStats factor_tiles;
  double log_z = 0;
  for (int r = 0; r < kRepeats + 2; ++r) {
    // A new mass each call, as in sampling the mass; or the same mass every call, as in a
    // search of the regularisation with the mass fixed (steps 1-5 reused from the 3rd call).
    const double theta = fixed_mass ? 1.0 : 1.0 + 1e-4 * r;
    const double t0 = cpu_ms();
    log_z = likelihood.log_likelihood(model, &theta);
    const double call = cpu_ms() - t0;
    std::vector<profiles::ProfileSpec> mass;
    model.mass_instance(&theta, mass);
    profiles::ProfileContext context;
    context.z_lens = model.z_lens();
    context.z_source = model.z_source();
    context.cosmology = model.cosmology();
    std::vector<double> ax(sub, 0.0), ay(sub, 0.0);
    const double t1 = cpu_ms();
    for (const auto& spec : mass)
      profiles::make_mass_profile(spec, context)
          ->add_deflections(problem.sub_pixel_x().data(), problem.sub_pixel_y().data(), sub, ax.data(), ay.data());
    const double trace = cpu_ms() - t1;
    const model::PixelisedFit fit = likelihood.fit(model, &theta);  // the inversion's own stage times
    if (r >= 2) {  // the first calls warm the caches
      call_ms.push_back(call);
      trace_ms.push_back(trace);
      stages.push_back(fit.inversion.times);
      factor_tiles = fit.inversion.factor_tiles;
    }
  }
  auto stage = [&](double inv::StageTimes::*field) {
    std::vector<double> v;
    for (const auto& t : stages) v.push_back(t.*field);
    return median(v);
  };
  std::printf("{\"name\":\"inversion/likelihood_ebpl_shear/%s%s\",\"pixels\":%d,\"sub_pixels\":%d,"
              "\"source_pixels\":%d,\"repeats\":%d,\"median_ms\":{\"tracing_ebpl_shear_sub_pixels\":%.3f,"
              "\"relocation\":%.3f,\"mesh\":%.3f,\"mapping\":%.3f,\"blurring\":%.3f,\"curvature\":%.3f,"
              "\"regularisation\":%.3f,\"factorisation\":%.3f,\"determinants\":%.3f,\"evidence\":%.3f,"
              "\"inversion_total\":%.3f,\"log_likelihood_call\":%.3f},\"ratio_to_goal_10ms\":%.3f,"
              "\"factor_tiles\":[%d,%d],\"factorisation_gflop\":%.4f,\"factorisation_gflop_per_s\":%.2f,"
              "\"log_evidence\":%.9f}\n",
              interpolation, fixed_mass ? "/fixed_mass" : "", problem.pixel_count(), sub,
              likelihood.mesh_centres().size(), kRepeats,
              median(trace_ms), stage(&inv::StageTimes::relocation), stage(&inv::StageTimes::mesh),
              stage(&inv::StageTimes::mapping), stage(&inv::StageTimes::blurring),
              stage(&inv::StageTimes::curvature), stage(&inv::StageTimes::regularisation),
              stage(&inv::StageTimes::factorisation), stage(&inv::StageTimes::determinants),
              stage(&inv::StageTimes::evidence), stage(&inv::StageTimes::total), median(call_ms),
              median(call_ms) / 10.0, factor_tiles.nonzero_tiles, factor_tiles.tiles,
              1e-9 * factor_tiles.flops,
              1e-6 * factor_tiles.flops / stage(&inv::StageTimes::factorisation), log_z);
  std::fflush(stdout);
}

// What this core's dense kernels reach, to set the tiled factorisation's rate against: Eigen's
// product C -= A B^T with the tile shapes the factorisation uses (a 1018 x 64 panel times a
// 64 x 64 tile) and its dense LLT of a 1018 x 1018 SPD matrix (CPU minima of 15 repeats).
void run_dense_kernel_rates() {
  const int n = 1018, b = 64;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd panel(n, b), tile(b, b), target = Eigen::MatrixXd::Zero(n, b);
  for (int i = 0; i < panel.size(); ++i) panel.data()[i] = normal(rng);
  for (int i = 0; i < tile.size(); ++i) tile.data()[i] = normal(rng);
  Eigen::MatrixXd g(n, n);
  for (int i = 0; i < g.size(); ++i) g.data()[i] = normal(rng);
  const Eigen::MatrixXd spd = g * g.transpose() + n * Eigen::MatrixXd::Identity(n, n);
  double product_ms = 1e300, llt_ms = 1e300;
  for (int r = 0; r < kRepeats; ++r) {
    double t0 = cpu_ms();
    for (int k = 0; k < 20; ++k) target.noalias() -= panel * tile.transpose();
    product_ms = std::min(product_ms, (cpu_ms() - t0) / 20);
    Eigen::MatrixXd a = spd;
    t0 = cpu_ms();
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(a);
    llt_ms = std::min(llt_ms, cpu_ms() - t0);
  }
  const double product_flops = 2.0 * n * b * b, llt_flops = static_cast<double>(n) * n * n / 3.0;
  std::printf("{\"name\":\"inversion/dense_kernel_rates\",\"repeats\":%d,\"min_ms\":{\"product_%dx%d_by_%dx%d\":%.4f,"
              "\"dense_llt_%d\":%.3f},\"gflop_per_s\":{\"product\":%.2f,\"dense_llt\":%.2f},\"check\":%.6g}\n",
              kRepeats, n, b, b, b, product_ms, n, llt_ms, 1e-6 * product_flops / product_ms,
              1e-6 * llt_flops / llt_ms, target(0, 0));
  std::fflush(stdout);
}

// The decomposed model's call (stars = 3 cored Sersics of fixed shape with one free Psi, as our
// p1 light fit; elliptical NFW; shear) on the same mock: Psi changes every call. Printed with
// what the stars' deflections at the sub-pixels cost when built per call (their 30-Gaussian
// decompositions and Faddeeva evaluations), which the likelihood's Psi = 1 cache replaces.
void run_likelihood_decomposed() {
  using namespace sublens;
  const sublens::imaging::Simulation mock = table1_mock();
  const char* fit_text = R"({"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.2, "source": 2.5},
    "mass": [{"type": "cored_sersic", "name": "stars", "centre": [0.0, 0.0], "q": 0.45, "phi": -57, "intensity": 0.49,
              "effective_radius": 0.005, "sersic_index": 7.56, "radius_break": 0.294, "mass_to_light": {"uniform": [0.8, 1.2]}},
             {"type": "cored_sersic", "name": "stars_1", "centre": [0.0, 0.0], "q": 0.48, "phi": -32, "intensity": 0.031,
              "effective_radius": 0.005, "sersic_index": 4.72, "radius_break": 0.962, "mass_to_light": {"same_as": "stars.mass_to_light"}},
             {"type": "cored_sersic", "name": "stars_2", "centre": [0.0, 0.0], "q": 0.79, "phi": -26, "intensity": 0.25,
              "effective_radius": 2.85, "sersic_index": 7.36, "radius_break": 0.885, "mass_to_light": {"same_as": "stars.mass_to_light"}},
             {"type": "nfw", "name": "dark", "centre": [0.03, 0.01], "q": 0.7, "phi": -45, "kappa_s": 0.1, "scale_radius": 13.8},
             {"type": "shear", "gamma1": -0.008, "gamma2": -0.057}],
    "source": {"type": "pixelised", "mesh": "magnification", "mesh_shape": [36, 36], "interpolation": "nearest_cell",
               "regularisation": {"type": "constant", "coefficient": 1.0}}})";
  const PixelisedFitOnMock fit(mock, fit_text);
  const auto& model = fit.model;
  const auto& likelihood = fit.likelihood;
  const auto& problem = likelihood.problem();
  const int sub = problem.sub_pixel_count();
  std::vector<double> call_ms, stars_ms;
  double log_z = 0;
  for (int r = 0; r < kRepeats + 2; ++r) {
    const double theta = 0.9 + 1e-3 * r;
    const double t0 = cpu_ms();
    log_z = likelihood.log_likelihood(model, &theta);
    const double call = cpu_ms() - t0;
    std::vector<profiles::ProfileSpec> mass;
    model.mass_instance(&theta, mass);
    profiles::ProfileContext context;
    std::vector<double> ax(sub, 0.0), ay(sub, 0.0);
    const double t1 = cpu_ms();
    for (const auto& spec : mass)
      if (spec.type == "cored_sersic")
        profiles::make_mass_profile(spec, context)
            ->add_deflections(problem.sub_pixel_x().data(), problem.sub_pixel_y().data(), sub, ax.data(), ay.data());
    const double stars = cpu_ms() - t1;
    if (r >= 2) {  // the first call fills the Psi = 1 cache
      call_ms.push_back(call);
      stars_ms.push_back(stars);
    }
  }
  std::printf("{\"name\":\"inversion/likelihood_decomposed_shear/nearest_cell\",\"pixels\":%d,\"sub_pixels\":%d,"
              "\"source_pixels\":%d,\"repeats\":%d,\"median_ms\":{\"stars_built_per_call_sub_pixels\":%.3f,"
              "\"log_likelihood_call\":%.3f},\"ratio_to_goal_10ms\":%.3f,\"log_evidence\":%.9f}\n",
              problem.pixel_count(), sub, likelihood.mesh_centres().size(), kRepeats, median(stars_ms),
              median(call_ms), median(call_ms) / 10.0, log_z);
  std::fflush(stdout);
}

// The positions threshold's cost per call (model/positions.hpp, the refine's): four image
// positions traced through the eBPL + shear lens, and through the decomposed lens (stars from
// their Psi = 1 cache at the positions, the elliptical NFW built per call as the likelihood
// builds it), against which the pixelised call's ~13-20 ms is the scale.
void run_positions_check() {
  using namespace sublens;
  const std::pair<const char*, const char*> lenses[] = {
      {"ebpl_shear", R"({"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.2, "source": 2.5},
        "mass": [{"type": "broken_power_law", "centre": [0.01, -0.02], "q": 0.8, "phi": 40,
                  "einstein_radius": {"uniform": [0.5, 1.5]}, "inner_slope": 0.3, "outer_slope": 1.0, "break_radius": 0.1},
                 {"type": "shear", "gamma1": 0.02, "gamma2": -0.01}]})"},
      {"decomposed_shear", R"({"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.2, "source": 2.5},
        "mass": [{"type": "cored_sersic", "name": "stars", "centre": [0.0, 0.0], "q": 0.45, "phi": -57, "intensity": 0.49,
                  "effective_radius": 0.005, "sersic_index": 7.56, "radius_break": 0.294, "mass_to_light": {"uniform": [0.8, 1.2]}},
                 {"type": "nfw", "name": "dark", "centre": [0.03, 0.01], "q": 0.7, "phi": -45, "kappa_s": 0.1, "scale_radius": 13.8},
                 {"type": "shear", "gamma1": -0.008, "gamma2": -0.057}]})"}};
  for (const auto& [name, text] : lenses) {
    const auto document = io::parse_json(text, "bench:positions");
    const model::ModelParameterisation model = model::ModelParameterisation::from_json(io::JsonNode(document));
    const model::PositionsCheck check({{0.96, 0.94, -0.06, -0.53}, {0.07, -0.27, -1.0, 0.51}, 0.2});
    profiles::ProfileContext context;
    context.deflection_window = 3.0;
    std::vector<double> call_us;
    double separation = 0;
    constexpr int kCalls = 200;
    for (int r = 0; r < kRepeats + 2; ++r) {
      const double t0 = cpu_ms();
      for (int k = 0; k < kCalls; ++k) {
        const double theta = 0.9 + 1e-4 * (r * kCalls + k);
        std::vector<profiles::ProfileSpec> mass;
        model.mass_instance(&theta, mass);
        separation = check.max_separation(context, mass);
      }
      if (r >= 2) call_us.push_back(1e3 * (cpu_ms() - t0) / kCalls);
    }
    std::printf("{\"name\":\"inversion/positions_check/%s\",\"positions\":4,\"repeats\":%d,"
                "\"median_us_per_call\":%.3f,\"last_separation\":%.6f}\n",
                name, kRepeats, median(call_us), separation);
    std::fflush(stdout);
  }
}

// "bench-inversion likelihood" runs only the full-likelihood lines (and the positions check's);
// "bench-inversion positions" only the positions check's; "bench-inversion ebpl" only the eBPL +
// shear nearest-cell call, the mass search's, ten times over (for a profiler).
int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "ebpl") {
    for (int k = 0; k < 10; ++k) run_likelihood("nearest_cell");
    return 0;
  }
  if (argc > 1 && std::string(argv[1]) == "kernels") {
    run_dense_kernel_rates();
    return 0;
  }
  if (argc > 1 && std::string(argv[1]) == "positions") {
    run_positions_check();
    return 0;
  }
  if (argc > 1 && std::string(argv[1]) == "likelihood") {
    run_dense_kernel_rates();
    run_likelihood("nearest_cell");
    run_likelihood("delaunay");
    run_likelihood("nearest_cell", true);
    run_likelihood_decomposed();
    run_positions_check();
    return 0;
  }
  inv::InversionSettings settings;
  settings.sub_grid = 4;
  // The stage lines repeat one tracing: reusing steps 1-5 would time nothing of them.
  settings.reuse_unchanged_tracing = false;
  const std::pair<const char*, inv::Solver> solvers[] = {
      {"tiled", inv::Solver::kTiled},
      {"dense", inv::Solver::kDense},
      {"eigen_simplicial", inv::Solver::kEigenSimplicial},
      {"cholmod_simplicial", inv::Solver::kCholmodSimplicial},
      {"cholmod_supernodal", inv::Solver::kCholmodSupernodal}};
  for (const auto& [name, solver] : solvers) {
    settings.solver = solver;
    settings.interpolation = inv::Interpolation::kNearestCell;
    run(std::string("nearest_cell/") + name, settings);
  }
  settings.interpolation = inv::Interpolation::kNearestCell;
  settings.solver = inv::Solver::kTiled;
  for (int tile : {16, 24, 48, 64, 128}) {
    settings.cholesky_tile = tile;
    run("nearest_cell/tiled_" + std::to_string(tile), settings);
  }
  settings.cholesky_tile = inv::InversionSettings{}.cholesky_tile;
  settings.interpolation = inv::Interpolation::kDelaunay;
  run("delaunay/tiled", settings);
  settings.interpolation = inv::Interpolation::kNearestCell;
  settings.reuse_unchanged_tracing = true;
  run("nearest_cell/tiled/same_tracing", settings);
  run_kmeans();
  run_likelihood("nearest_cell");
  run_likelihood("delaunay");
  run_likelihood("nearest_cell", true);
  run_dense_kernel_rates();
  run_likelihood_decomposed();
  return 0;
}
