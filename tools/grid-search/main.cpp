// grid-search: the subhalo grid search of paper §3.2.4. With no mode flag it runs the
// baseline, every cell and the collection in one process; --baseline, --cell K and --collect
// run one part each, so Make or a cluster runs the cells in parallel. Writes into -o DIR:
// baseline.json, cells/<k>.json (+ samples and fit images), grid.json and grid.fits;
// --mesh-noise N then re-evaluates a pixelised grid's maxima on N other KMeans meshes
// (mesh_noise.json).
// --with-subhalo REFINE.json runs the second-subhalo search (paper §5.2.2): the first subhalo
// stays in the model (and in the baseline) with its priors passed from the refine posterior.
// Every input is checked before anything is written.
#include <filesystem>
#include <optional>

#include "cli/tool.hpp"
#include "core/error.hpp"
#include "imaging/dataset.hpp"
#include "io/atomic_output.hpp"
#include "pipeline/prior_passing.hpp"
#include "pipeline/subhalo_search.hpp"

int main(int argc, char** argv) {
  using namespace sublens;
  cli::Tool tool("grid-search", "Subhalo grid search: Delta L = max ln L(cell with an NFW subhalo) - max ln L(no "
                 "subhalo) over an n x n grid (He et al. 2022 §3.2.4); -o names the output folder", argc, argv,
                 cli::Tool::Output::kFolder);
  std::string dataset_path, smooth_path, with_subhalo;
  pipeline::SubhaloSearchSettings settings;
  pipeline::RunOptions options;
  int cell = -1, mesh_noise = 0;
  bool baseline_only = false, collect_only = false;
  auto& app = tool.app();
  app.add_option("DATASET", dataset_path, "dataset FITS")->required();
  app.add_option("SMOOTH", smooth_path, "fit-smooth's smooth.json")->required();
  app.add_option("--cell", cell, "run only this cell (k = row * n + column, row 0 at the bottom)")
      ->check(cli::non_negative_integer());
  app.add_flag("--baseline", baseline_only, "run only the no-subhalo baseline refit");
  app.add_flag("--collect", collect_only, "only assemble grid.json and grid.fits from finished parts");
  app.add_option("--mesh-noise", mesh_noise, "after --collect, a pixelised grid only: evaluate the baseline's and every cell's maximum again on this many other KMeans brightness meshes (no refit) and write mesh_noise.json: how much Delta L depends on the mesh")
      ->check(CLI::PositiveNumber);
  app.add_option("--cells-per-side", settings.grid.cells_per_side, "grid cells per side (1 to 50)")->capture_default_str();
  app.add_option("--half-extent", settings.grid.half_extent, "grid half-size [arcsec]; the cells must lie inside the image")->capture_default_str();
  app.add_option("--live-points", settings.cell_live_points, "live points per cell")->check(CLI::Range(2, 100000))->capture_default_str();
  app.add_option("--baseline-live-points", settings.baseline_live_points, "live points of the baseline")->check(CLI::Range(2, 100000))->capture_default_str();
  app.add_option("--dlogz", settings.dlogz, "sampler stopping tolerance")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--slices", settings.slices, "slice moves (or walk steps) per new point (0: the sampler's default)")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--slices-per-dimension", settings.slices_per_dimension, "round(this x free parameters) slice moves per new point; overrides --slices when > 0")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--polish-calls", settings.polish_calls, "Nelder-Mead calls polishing each search's maximum ln L (0: none)")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--repolish-cells", settings.repolish_cells, "with --polish-calls: collecting polishes the baseline again from the macro models of up to this many best cells (0: none)")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--repolish-above", settings.repolish_above, "... of cells whose Delta L exceeds this")->capture_default_str();
  app.add_option("--repolish-cells-from-baseline", settings.repolish_cells_from_baseline_calls,
                 "with --collect: also polish every cell, this many calls, from the best baseline point with the cell's best subhalo added, keeping the better maximum (0: none)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--polish-method", settings.polish_method, "how the polish maximises: nelder_mead (with restarts) or bobyqa (Powell's quadratic models)")->check(CLI::IsMember({"nelder_mead", "bobyqa"}))->capture_default_str();
  app.add_option("--cell-search", settings.cell_search, "nested (the paper's: sample each cell and the baseline, then polish) or optimise (no sampler: polish from the smooth fit's maximum with the subhalo at the cell's centre, one start per --optimise-log10-masses; no evidence)")->check(CLI::IsMember({"nested", "optimise"}))->capture_default_str();
  app.add_option("--optimise-log10-masses", settings.optimise_log10_masses, "with --cell-search optimise: the subhalo's starting log10 m200 values")->expected(1, 20)->capture_default_str();
  app.add_option("--optimise-screen-draws", settings.optimise_screen_draws, "with --cell-search optimise: subhaloes drawn from the cell's priors and evaluated on the smooth macro model before the polish, which starts from the best of them and the centre starts (0: centre starts only)")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--optimise-polish-starts", settings.optimise_polish_starts, "with --cell-search optimise: polish only the best this many of the screened draws and centre starts (0: one per --optimise-log10-masses)")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--optimise-macro-step", settings.optimise_macro_step, "with --cell-search optimise: the first step in the unit cube of every macro-model parameter (0: twice the smooth fit's posterior sd)")->check(CLI::Range(0.0, 0.5))->capture_default_str();
  app.add_option("--sampler-method", settings.method, "proposal method")->check(CLI::IsMember({"auto", "uniform", "slice", "walk"}))->capture_default_str();
  std::string source_interpolation;
  app.add_option("--source-interpolation", source_interpolation, "a pixelised source's interpolation for the baseline and cells (default: the smooth fit's): nearest_cell (the paper's) or delaunay (continuous in the mass parameters)")->check(CLI::IsMember({"nearest_cell", "delaunay"}));
  std::string surrogate_interpolation;
  app.add_option("--surrogate-interpolation", surrogate_interpolation, "with --cell-search optimise and a pixelised source: screen and polish the baseline and each cell on this interpolation of the mesh (delaunay: continuous in the mass parameters), then polish the best point on the grid's own likelihood")->check(CLI::IsMember({"nearest_cell", "delaunay"}));
  app.add_option("--surrogate-polish-calls", settings.surrogate_polish_calls, "with --surrogate-interpolation: calls of that last polish (0: --polish-calls)")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--checkpoint-seconds", options.checkpoint_seconds, "seconds between the sampler's checkpoints (a killed run resumes from the last)")->check(CLI::PositiveNumber)->capture_default_str();
  std::string prior_passing_path;
  app.add_option("--prior-passing", prior_passing_path, "a sublens/prior-passing JSON: the floors of the priors passed from the smooth fit's posterior to the macro model (default: the smooth fit's own)");
  app.add_option("--with-subhalo", with_subhalo, "refine.json of a first subhalo to keep in the model (second-subhalo search)");
  return tool.run([&] {
    options.seed = tool.common().seed;
    options.threads = tool.common().threads;
    options.quiet = tool.common().quiet;
    options.min_live_points = 2;
    if ((cell >= 0) + baseline_only + collect_only + (mesh_noise > 0) > 1) {
      throw core::InputError(core::Location{"", "--cell"},
                             "give at most one of --cell, --baseline, --collect, --mesh-noise");
    }
    io::InputFile dataset_file(dataset_path);
    tool.record_input(dataset_path, dataset_file.local_path());
    tool.record_input(smooth_path, smooth_path);
    const imaging::Dataset dataset = imaging::read_dataset(dataset_file.local_path(), dataset_path);
    const pipeline::DatasetRef ref = pipeline::DatasetRef::of(dataset, dataset_path);
    const auto smooth_document = io::read_json(smooth_path);
    io::require_schema(smooth_document, pipeline::kResultSchema, pipeline::kResultVersion);
    const io::JsonNode smooth(smooth_document);
    std::optional<io::JsonDocument> refine_document;
    std::optional<io::JsonNode> refine;
    if (!with_subhalo.empty()) {
      refine_document = io::read_json(with_subhalo);
      io::require_schema(*refine_document, pipeline::kRefineSchema, 1);
      tool.record_input(with_subhalo, with_subhalo);
      refine.emplace(*refine_document);
    }
    if (!prior_passing_path.empty()) {
      settings.prior_passing = pipeline::read_prior_passing_file(prior_passing_path);
      tool.record_input(prior_passing_path, prior_passing_path);
    }
    if (!source_interpolation.empty()) settings.source_overrides["interpolation"] = source_interpolation;
    if (!surrogate_interpolation.empty()) {
      if (settings.cell_search != "optimise") {
        throw core::InputError(core::Location{"", "--surrogate-interpolation"}, "a surrogate likelihood needs --cell-search optimise",
                               settings.cell_search, "optimise");
      }
      settings.surrogate_source["interpolation"] = surrogate_interpolation;
      if (settings.surrogate_polish_calls == 0) settings.surrogate_polish_calls = settings.polish_calls;
    }
    const pipeline::GridBase base = pipeline::grid_base(smooth, refine ? &*refine : nullptr, settings, ref);
    if (cell >= 0) pipeline::cell_bounds(settings.grid, cell);  // the range check, before any output
    if (refine) tool.progress("second-subhalo search: the grid's subhalo is \"" + base.subhalo_name + "\"");
    if (collect_only && !std::filesystem::is_directory(tool.common().output)) {
      throw core::InputError(core::Location{tool.common().output, ""}, "no grid folder to collect", {},
                             "the -o folder of the grid's --baseline and --cell K runs");
    }
    const std::string directory = tool.make_output_folder();
    if (baseline_only) {
      pipeline::run_baseline(base, settings, ref, options, directory, tool.provenance());
      return;
    }
    if (mesh_noise > 0) {
      const io::Json noise = pipeline::grid_mesh_noise(base, settings, ref, directory, mesh_noise, tool.provenance(),
                                                       [&](const std::string& line) { tool.progress(line); });
      const io::Json& other = noise["max"]["grid_max_other_meshes"];
      tool.progress("grid max Delta L " +
                    core::to_string_exact(noise["max"]["recorded_delta_log_likelihood"].get<double>()) +
                    "; on " + std::to_string(other.value("meshes", 0)) + " other meshes " +
                    (other.contains("mean") ? core::to_string_exact(other["mean"].get<double>()) + " +- " +
                                                  core::to_string_exact(other["sd"].get<double>())
                                            : std::string("none evaluated")));
      return;
    }
    if (cell >= 0) {
      pipeline::run_cell(base, cell, settings, ref, options, directory, tool.provenance());
      return;
    }
    if (!collect_only) {
      pipeline::run_baseline(base, settings, ref, options, directory, tool.provenance());
      for (int k = 0; k < settings.grid.cell_count(); ++k) {
        tool.progress("cell " + std::to_string(k) + " (" + std::to_string(k + 1) + " of " +
                      std::to_string(settings.grid.cell_count()) + ")");
        pipeline::run_cell(base, k, settings, ref, options, directory, tool.provenance());
      }
    }
    const io::Json grid = pipeline::collect_grid(base, settings, ref, directory, tool.provenance());
    tool.progress("max Delta L " + core::to_string_exact(grid["max"]["delta_log_likelihood"].get<double>()) +
                  " in cell " + std::to_string(grid["max"]["cell"].get<int>()) + ": " +
                  grid["max"]["verdict"].get<std::string>());
  });
}
