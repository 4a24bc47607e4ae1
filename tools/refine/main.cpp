// refine: the last stage of the subhalo pipeline (paper §3.2.4): the macro model plus a
// subhalo whose position has a Gaussian prior (sigma 0.5") at the best cell's
// maximum-likelihood position and whose log10 m200 is uniform in [6, 11]; writes refine.json
// (medians, 68% and 99% intervals, Delta L and Delta ln Z against the baseline, and with
// --truth whether the truth lies inside them and the mass bias factor).
#include <filesystem>
#include <iostream>
#include <optional>

#include "cli/tool.hpp"
#include "core/error.hpp"
#include "imaging/dataset.hpp"
#include "io/atomic_output.hpp"
#include "pipeline/subhalo_search.hpp"

int main(int argc, char** argv) {
  using namespace sublens;
  cli::Tool tool("refine", "Refine the best grid cell's subhalo (He et al. 2022 §3.2.4); -o names the output folder",
                 argc, argv, cli::Tool::Output::kFolder);
  std::string dataset_path, grid_path, truth_path;
  double only_if_above = -1e300;
  pipeline::SubhaloSearchSettings settings;
  pipeline::RunOptions options;
  auto& app = tool.app();
  app.add_option("DATASET", dataset_path, "dataset FITS")->required();
  app.add_option("GRID", grid_path, "grid-search's grid.json")->required();
  app.add_option("--truth", truth_path, "simulate's truth.json: check the intervals against the true subhalo");
  app.add_option("--checkpoint-seconds", options.checkpoint_seconds, "seconds between the sampler's checkpoints (a killed run resumes from the last)")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--live-points", settings.refine_live_points, "live points")->check(CLI::Range(2, 100000))->capture_default_str();
  app.add_option("--dlogz", settings.dlogz, "sampler stopping tolerance")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--slices", settings.slices, "slice moves (or walk steps) per new point (0: the sampler's default)")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--slices-per-dimension", settings.slices_per_dimension, "round(this x free parameters) slice moves per new point; overrides --slices when > 0")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--ensemble-steps", settings.ensemble_steps, "refine the posterior by an affine-invariant ensemble of this many steps after sampling (0: none; sampler/ensemble.hpp)")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--polish-calls", settings.polish_calls, "Nelder-Mead calls polishing each search's maximum ln L (0: none)")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--polish-method", settings.polish_method, "how the polish maximises: nelder_mead (with restarts) or bobyqa (Powell's quadratic models)")->check(CLI::IsMember({"nelder_mead", "bobyqa"}))->capture_default_str();
  app.add_option("--sampler-method", settings.method, "proposal method")->check(CLI::IsMember({"auto", "uniform", "slice", "walk"}))->capture_default_str();
  app.add_option("--from-cell", settings.refine_from_cell,
                 "start from this cell's best subhalo (index as grid.json's cells) instead of the grid's maximum: "
                 "a diagnostic of a cell the grid found empty (--only-if-above still reads the grid's maximum)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--macro-priors", settings.refine_macro_priors,
                 "the lens (and parametric source) priors: cell = the smooth fit's passed priors centred on the start "
                 "cell's maximum (the paper's software: priors from the grid result), smooth = as passed from the smooth fit")
      ->check(CLI::IsMember({"cell", "smooth"}))->capture_default_str();
  app.add_option("--positions", settings.refine_positions,
                 "the positions threshold (the paper's software's): baseline = every lens model tried must trace the "
                 "multiple images of the grid baseline's brightest source point (baseline.json beside GRID) to within "
                 "the threshold, else it is rejected; none = no threshold")
      ->check(CLI::IsMember({"baseline", "none"}))->capture_default_str();
  app.add_option("--positions-threshold-floor", settings.refine_positions_minimum_threshold,
                 "the threshold's floor [arcsec]: max(3 x the baseline's own traced separation, this)")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--position-sigma", settings.refine_position_sigma, "Gaussian position prior sigma [arcsec]")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--only-if-above", only_if_above,
                 "skip (and record why) when the grid's max Delta L is not above this (the paper: 5)");
  return tool.run([&] {
    options.seed = tool.common().seed;
    options.threads = tool.common().threads;
    options.quiet = tool.common().quiet;
    options.min_live_points = 2;
    io::InputFile dataset_file(dataset_path);
    tool.record_input(dataset_path, dataset_file.local_path());
    tool.record_input(grid_path, grid_path);
    const auto grid_document = io::read_json(grid_path);
    io::require_schema(grid_document, pipeline::kGridSchema, 1);
    const io::JsonNode grid(grid_document);
    // Every input is checked before the output folder is made.
    const imaging::Dataset dataset = imaging::read_dataset(dataset_file.local_path(), dataset_path);
    const pipeline::DatasetRef ref = pipeline::DatasetRef::of(dataset, dataset_path);
    pipeline::require_same_dataset(grid, ref);
    pipeline::refine_start_cell(grid, settings);
    std::optional<io::JsonDocument> truth;
    std::optional<io::JsonNode> truth_node;
    if (!truth_path.empty()) {
      truth = io::read_json(truth_path);
      io::require_schema(*truth, "sublens/simulation-truth", 1);
      tool.record_input(truth_path, truth_path);
      truth_node.emplace(*truth);
    }
    const std::string directory = tool.common().output;
    const double max_dl = grid.at("max").at("delta_log_likelihood").number();
    if (!(max_dl > only_if_above)) {
      tool.make_output_folder();
      io::Json skipped = io::make_document(pipeline::kRefineSchema, 1);
      skipped["skipped"] = true;
      skipped["reason"] = "the grid's max Delta L " + core::to_string_exact(max_dl) + " is not above " +
                          core::to_string_exact(only_if_above);
      skipped["grid"] = grid_path;
      skipped["positions"] = settings.refine_positions == "none" ? "none" : "not set: the refine was skipped";
      skipped["dataset"] = {{"path", ref.label}, {"sha256", ref.sha256}};
      skipped["provenance"] = tool.provenance().to_json();
      io::write_json((std::filesystem::path(directory) / "refine.json").string(), skipped);
      tool.progress("skipped: " + skipped["reason"].get<std::string>());
      return;
    }
    // A skipped refine reads no cell; one that runs is checked before its output folder is made.
    if (const auto cell_input = pipeline::refine_cell_input(grid, settings)) {
      if (!std::filesystem::exists(*cell_input)) {
        throw core::InputError(core::Location{*cell_input, {}}, "the refine's start cell result is missing", {},
                               "the grid's cells/ beside its grid.json (or --macro-priors smooth)");
      }
      tool.record_input(*cell_input, *cell_input);
    }
    pipeline::require_fit_mask(ref, model::LikelihoodSettings::from_json(grid.at("likelihood")),
                               core::Location{grid_path, "likelihood.mask_radius"});
    if (const auto baseline_input = pipeline::refine_baseline_input(grid, settings)) {
      if (!std::filesystem::exists(*baseline_input)) {
        throw core::InputError(core::Location{*baseline_input, {}}, "the grid's baseline result (for the positions threshold) is missing",
                               {}, "grid-search --baseline's baseline.json beside GRID (or --positions none)");
      }
      pipeline::read_refine_baseline(grid, settings, ref);
      tool.record_input(*baseline_input, *baseline_input);
    }
    tool.make_output_folder();
    const io::Json result = pipeline::run_refine(grid, settings, ref, truth_node ? &*truth_node : nullptr, options,
                                                 directory, tool.provenance());
    // A refine that ends far below the grid's best cell did not converge (too few live points
    // for its dimension): its mass is not the cell's subhalo. Said even with -q.
    const double grid_dl = grid.at("max").at("delta_log_likelihood").number();
    const double refine_dl = result["delta_log_likelihood"].get<double>();
    if (refine_dl < grid_dl - 10) {
      std::cerr << "refine: warning: the refine's Delta lnL " << refine_dl << " is " << grid_dl - refine_dl
                << " below the grid's best cell (" << grid_dl
                << "): the search did not reach the cell's maximum; more live points, or --polish-calls\n";
    }
    const auto& mass = result["posterior"]["subhalo.log10_m200"];
    tool.progress("log10 m200 = " + core::to_string_exact(mass["median"].get<double>()) + " [68%: " +
                  core::to_string_exact(mass["interval_68"][0].get<double>()) + ", " +
                  core::to_string_exact(mass["interval_68"][1].get<double>()) + "]");
  });
}
