// fit-smooth: the smooth lens fit of paper §3.2 / Appendix A, a chain of nested-sampling
// searches read from a pipeline file; writes DIR/<search>.json, samples and fit images per
// search and DIR/smooth.json, the result grid-search and refine start from.
#include <filesystem>

#include "cli/tool.hpp"
#include "core/error.hpp"
#include "imaging/dataset.hpp"
#include "io/atomic_output.hpp"
#include "pipeline/pipeline.hpp"
#include "pipeline/search.hpp"

namespace {
std::string default_pipeline(const char* argv0, const std::string& source, const std::string& model) {
  namespace fs = std::filesystem;
  const fs::path exe = fs::weakly_canonical(fs::path(argv0));
  const fs::path candidate = exe.parent_path().parent_path() / "experiments" / "pipelines" / (source + "-" + model + ".json");
  return candidate.string();
}
}  // namespace

int main(int argc, char** argv) {
  using namespace sublens;
  cli::Tool tool("fit-smooth", "Fit a smooth lens model (eBPL or decomposed + shear) to a dataset by a chain of "
                 "nested-sampling searches (He et al. 2022 §3.2, Appendix A); -o names the output folder",
                 argc, argv, cli::Tool::Output::kFolder);
  std::string dataset_path, model_kind = "ebpl", source_kind = "parametric", stellar_path, pipeline_path;
  pipeline::RunOptions options;
  tool.app().add_option("DATASET", dataset_path, "dataset FITS (simulate's output; '-' for stdin)")->required();
  tool.app().add_option("--model", model_kind, "mass model")->check(CLI::IsMember({"ebpl", "decomposed"}))->capture_default_str();
  tool.app().add_option("--source", source_kind, "source model")->check(CLI::IsMember({"parametric", "pixelised"}))->capture_default_str();
  tool.app().add_option("--stellar", stellar_path, "fit-light result: the decomposed model's stellar mass");
  tool.app().add_option("--pipeline", pipeline_path, "pipeline JSON (default experiments/pipelines/<source>-<model>.json)");
  tool.app().add_option("--live-points-scale", options.live_points_scale, "multiply every search's live points")
      ->check(CLI::Range(0.01, 100.0))->capture_default_str();
  tool.app().add_option("--reuse-from", options.reuse_from,
                        "another fit-smooth output folder: identical finished searches (same model, dataset, "
                        "sampler settings and seed) are copied from it instead of rerun; repeatable");
  tool.app().add_option("--stop-after", options.stop_after,
                        "run the chain up to this search only (no smooth.json): a dataset's shared first search, "
                        "which the other chains then take with --reuse-from");
  tool.app().add_option("--external-priors", options.external_priors,
                        "a result JSON (e.g. another chain's smooth.json): the pipeline's searches with "
                        "\"external_priors\" take those parameters' priors from its posterior");
  tool.app().add_option("--checkpoint-seconds", options.checkpoint_seconds, "seconds between the sampler's checkpoints (a killed run resumes from the last)")->check(CLI::PositiveNumber)->capture_default_str();
  return tool.run([&] {
    options.seed = tool.common().seed;
    options.threads = tool.common().threads;
    options.quiet = tool.common().quiet;
    if (model_kind == "decomposed" && stellar_path.empty()) {
      throw core::InputError(core::Location{"", "--stellar"}, "the decomposed model needs the stellar light fit",
                             {}, "--stellar LIGHT.json from fit-light");
    }
    if (pipeline_path.empty()) pipeline_path = default_pipeline(argv[0], source_kind, model_kind);
    const pipeline::Pipeline pipeline = pipeline::Pipeline::read(pipeline_path);
    tool.record_input(pipeline_path, pipeline_path);
    io::InputFile dataset_file(dataset_path);
    tool.record_input(dataset_path, dataset_file.local_path());
    const imaging::Dataset dataset = imaging::read_dataset(dataset_file.local_path(), dataset_path);
    std::optional<io::JsonDocument> stellar;
    std::optional<io::JsonNode> stellar_node;
    if (!stellar_path.empty()) {
      stellar = io::read_json(stellar_path);
      io::require_schema(*stellar, "sublens/model", 1);  // fit-light's output, checked even where unused
      tool.record_input(stellar_path, stellar_path);
      stellar_node.emplace(*stellar);
    }
    if (!options.external_priors.empty()) tool.record_input(options.external_priors, options.external_priors);
    pipeline::DatasetRef ref = pipeline::DatasetRef::of(dataset, dataset_path);
    pipeline::check_pipeline_inputs(pipeline, ref, stellar_node ? &*stellar_node : nullptr, options);
    const std::string directory = tool.make_output_folder();
    const io::Json smooth = pipeline::run_pipeline(pipeline, ref, stellar_node ? &*stellar_node : nullptr, options,
                                                   directory, tool.provenance());
    const io::Json& evidence = smooth["log_evidence"];  // null after an optimised search
    tool.progress("max ln L " + core::to_string_exact(smooth["max_log_likelihood"].get<double>()) + ", ln Z " +
                  (evidence.is_number() ? core::to_string_exact(evidence.get<double>()) : std::string("none (optimised)")) +
                  "; wrote " + directory + "/" +
                  (options.stop_after.empty() ? std::string("smooth") : options.stop_after) + ".json");
  });
}
