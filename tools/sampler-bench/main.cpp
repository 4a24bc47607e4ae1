// sampler-bench: runs the nested sampler on a test problem with known evidence and prints one
// JSON object: problem, dim, logz, logz_err, truth (computed inside, independently of the
// sampler), calls, wall_s (and a few diagnostics).
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "cli/tool.hpp"
#include "io/atomic_output.hpp"
#include "io/json.hpp"
#include "sampler/nested.hpp"
#include "sampler/test_problems.hpp"

int main(int argc, char** argv) {
  using namespace sublens;
  cli::Tool tool("sampler-bench",
                 "Nested sampling of a test problem with known ln Z; prints one JSON object.", argc,
                 argv, cli::Tool::Output::kOptional);
  std::string problem_name;
  int dim = 2;
  double rho = 0.9;
  double twist = 0.5;
  int live = 400;
  double dlogz = 0.1;
  std::string method = "auto";
  int slices = 0;
  double slices_per_dimension = 0.0;
  int ensemble_steps = 0;
  std::string checkpoint;
  bool clustering = false;
  std::string slice_bracket = "chord";
  auto& app = tool.app();
  app.add_option("--problem", problem_name, "correlated-gaussian, shells, eggbox, rosenbrock-pairs, twisted-gaussian or gaussian-pair")
      ->required()
      ->check(CLI::IsMember({"correlated-gaussian", "shells", "eggbox", "rosenbrock-pairs", "twisted-gaussian",
                                    "gaussian-pair"}));
  app.add_option("--dim", dim, "dimension")->check(CLI::Range(1, 100))->capture_default_str();
  app.add_option("--rho", rho, "correlation of the correlated Gaussian")->capture_default_str();
  app.add_option("--twist", twist, "the twisted Gaussian's bend b")->capture_default_str();
  app.add_option("--live", live, "live points")->check(CLI::Range(2, 1000000))->capture_default_str();
  app.add_option("--dlogz", dlogz, "stopping tolerance on the remaining ln Z")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--method", method, "auto, uniform, slice or walk")
      ->check(CLI::IsMember({"auto", "uniform", "slice", "walk"}))
      ->capture_default_str();
  app.add_option("--slices", slices, "slice moves per new point (0 = auto)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--slices-per-dimension", slices_per_dimension,
                 "slice moves per new point per free parameter (overrides --slices when > 0)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--ensemble-steps", ensemble_steps,
                 "refine the posterior by an affine-invariant ensemble of this many steps (0 = none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--slice-bracket", slice_bracket,
                 "a slice's first bracket: the ellipsoid's chord, or Neal's stepping out (SliceBracket)")
      ->check(CLI::IsMember({"chord", "stepping-out"}))
      ->capture_default_str();
  app.add_flag("--clustering", clustering, "per-cluster volumes for separated modes (Settings::clustering)");
  app.add_option("--checkpoint", checkpoint, "checkpoint file (resumed when it exists)");
  return tool.run([&] {
    const sampler::TestProblem problem = sampler::make_test_problem(problem_name, dim, rho, twist);
    sampler::Settings settings;
    settings.live_points = live;
    settings.dlogz = dlogz;
    settings.threads = tool.common().threads;
    settings.seed = tool.common().seed;
    settings.method = sampler::parse_method(method);
    settings.slices = slices;
    settings.slices_per_dimension = slices_per_dimension;
    settings.checkpoint_path = checkpoint;
    settings.clustering = clustering;
    settings.slice.bracket = sampler::parse_slice_bracket(slice_bracket);
    settings.ensemble.steps = ensemble_steps;
    settings.quiet = tool.common().quiet;
    settings.label = "sampler-bench " + problem_name + " " + std::to_string(dim) + "-D";
    const sampler::Result result = sampler::run_nested(problem.priors, problem.log_likelihood, settings);
    io::Json out = io::Json::object();
    out["problem"] = problem_name;
    out["dim"] = dim;
    if (problem_name == "correlated-gaussian") out["rho"] = rho;
    if (problem_name == "twisted-gaussian") out["twist"] = twist;
    out["logz"] = result.log_z;
    out["logz_err"] = result.log_z_err;
    out["truth"] = problem.truth;
    out["calls"] = result.calls;
    out["wall_s"] = result.wall_seconds;
    out["logz_err_information"] = result.log_z_err_information;
    out["iterations"] = result.iterations;
    out["live"] = live;
    out["dlogz"] = dlogz;
    out["method"] = result.method;
    out["slices"] = result.slices;
    out["threads"] = result.threads;
    out["seed"] = result.seed;
    out["ess"] = result.effective_sample_size;
    out["failed_chains"] = result.failed_chains;
    out["uniform_points"] = result.uniform_points;
    out["stale_proposals"] = result.stale_proposals;
    out["insertion_index"] = result.insertion.to_json();
    out["clusters"] = result.clusters;
    out["max_clusters"] = result.max_clusters;
    if (std::isfinite(problem.mode_weight)) {
      // Posterior mass with x_1 < 0, sampled and true.
      double left = 0.0;
      for (std::size_t i = 0; i < result.samples.size(); ++i) {
        if (result.samples[i][0] < 0.0) left += std::exp(result.log_weight[i]);
      }
      out["mode_weight"] = left;
      out["mode_weight_truth"] = problem.mode_weight;
    }
    out["truth_method"] = problem.truth_method;
    if (result.ensemble_steps > 0) out["ensemble"] = result.ensemble_json();
    // The posterior's width: E_post[ln L] (sampled) against the problem's value when known,
    // and the weighted mean and sd of the first two parameters.
    out["posterior_mean_log_l"] = result.posterior_mean_log_likelihood();
    if (std::isfinite(problem.posterior_mean_log_likelihood)) {
      out["posterior_mean_log_l_truth"] = problem.posterior_mean_log_likelihood;
    }
    std::vector<std::string> names;
    for (int i = 0; i < dim; ++i) names.push_back("x" + std::to_string(i + 1));
    const auto summary = result.summarise(names);
    io::Json moments = io::Json::array();
    for (int i = 0; i < std::min(dim, 2); ++i) {
      moments.push_back(io::Json::array({summary[static_cast<std::size_t>(i)].mean,
                                         summary[static_cast<std::size_t>(i)].sd}));
    }
    out["mean_sd"] = moments;
    const std::string text = out.dump() + "\n";
    if (tool.common().output.empty() || tool.common().output == "-") {
      std::cout << text << std::flush;
    } else {
      io::write_text_atomic(tool.common().output, text);
    }
  });
}
