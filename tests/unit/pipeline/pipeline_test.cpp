#include "pipeline/pipeline.hpp"

#include <algorithm>

#include <filesystem>

#include <gtest/gtest.h>

#include "model/parameterisation.hpp"

#include "core/error.hpp"
#include "imaging/simulation.hpp"
#include "io/atomic_output.hpp"
#include "lensing/lens_model.hpp"
#include "pipeline/search.hpp"
#include "support/test_support.hpp"

namespace sublens::pipeline {
namespace {

TEST(Pipeline, ReadsTheShippedParametricPipelines) {
  for (const char* name : {"parametric-ebpl.json", "parametric-decomposed.json"}) {
    const Pipeline pipeline = Pipeline::read(std::string("experiments/pipelines/") + name);
    ASSERT_EQ(pipeline.searches.size(), 2u) << name;
    EXPECT_EQ(pipeline.searches[0].sampling.live_points, 50);
    EXPECT_EQ(pipeline.searches[1].sampling.slices_per_dimension, 1.0);
    EXPECT_EQ(pipeline.searches[1].priors_from, "source_parametric");
    EXPECT_EQ(pipeline.likelihood["mask_radius"].get<double>(), 3.0);
    // The paper's mass pipeline (section 3.2): the shear keeps its broad uniform prior, not one
    // passed from the SIE fit.
    const auto& fresh = pipeline.searches[1].fresh;
    EXPECT_NE(std::find(fresh.begin(), fresh.end(), "shear.*"), fresh.end()) << name;
  }
}

TEST(Pipeline, RejectsForwardPriorReferencesAndDuplicates) {
  auto parse = [](const std::string& text) {
    return Pipeline::from_json(io::parse_json(text, "p.json"));
  };
  EXPECT_THROW(parse(R"({"schema": "sublens/pipeline", "version": 1, "searches": [
      {"name": "a", "model": {}, "priors_from": "b"}, {"name": "b", "model": {}}]})"),
               core::DataError);
  EXPECT_THROW(parse(R"({"schema": "sublens/pipeline", "version": 1, "searches": [
      {"name": "a", "model": {}}, {"name": "a", "model": {}}]})"),
               core::DataError);
  EXPECT_THROW(parse(R"({"schema": "sublens/pipeline", "version": 1, "searches": []})"), core::DataError);
  EXPECT_THROW(parse(R"({"schema": "sublens/pipeline", "version": 1, "searches": [
      {"name": "a", "model": {}, "sampler": {"live_points": 1}}]})"),
               core::DataError);
  EXPECT_THROW(parse(R"({"schema": "sublens/pipeline", "version": 1, "searches": [
      {"name": "a", "model": {}, "sampler": {"slices_per_dimension": -1}}]})"),
               core::DataError);
  EXPECT_THROW(parse(R"({"schema": "sublens/pipeline", "version": 1, "searches": [
      {"name": "a", "model": {}, "sampler": {"ensemble_steps": -1}}]})"),
               core::DataError);
  const Pipeline ok = parse(R"({"schema": "sublens/pipeline", "version": 1, "searches": [
      {"name": "a", "model": {}, "sampler": {"slices_per_dimension": 1.5, "ensemble_steps": 300}}]})");
  EXPECT_EQ(ok.searches[0].sampling.slices_per_dimension, 1.5);
  EXPECT_EQ(ok.searches[0].sampling.ensemble_steps, 300);
}

TEST(Pipeline, InputsAreCheckedUpToTheSearchToStopAfter) {
  // A decomposed chain stopped before its stellar search runs without --stellar; run whole it
  // is refused before anything is written, naming the search.
  const imaging::Dataset dataset = [] {
    imaging::SimulationSettings settings;
    settings.size = 20;
    settings.pixel_scale = 0.1;
    const auto truth = io::parse_json(R"({"schema": "sublens/model", "version": 1,
      "redshifts": {"lens": 0.2, "source": 2.5},
      "mass": [{"type": "sie", "centre": [0.0, 0.0], "q": 0.8, "phi": 30, "einstein_radius": 0.6}],
      "source": {"type": "sersic", "centre": [0.0, 0.0], "q": 0.7, "phi": 0, "intensity": 1.0,
                 "effective_radius": 0.2, "sersic_index": 1.0}})", "truth.json");
    return imaging::simulate(lensing::LensModel::from_json(io::JsonNode(truth)), settings, 1).dataset;
  }();
  const std::string text = R"({"schema": "sublens/pipeline", "version": 1, "likelihood": {"mask_radius": 0.9},
    "searches": [
      {"name": "first", "sampler": {"live_points": 10},
       "model": {"schema": "sublens/model", "version": 1,
         "mass": [{"type": "sie", "name": "lens", "centre": [0.0, 0.0], "q": 0.8, "phi": 30,
                   "einstein_radius": {"uniform": [0.4, 0.8]}}],
         "source": {"type": "sersic", "name": "source", "centre": [0.0, 0.0], "q": 0.7, "phi": 0, "intensity": 1.0,
                    "effective_radius": 0.2, "sersic_index": 1.0}}},
      {"name": "stars", "sampler": {"live_points": 10},
       "model": {"schema": "sublens/model", "version": 1,
         "mass": [{"type": "stellar", "name": "stars", "mass_to_light": {"uniform": [0.8, 1.2]}}],
         "source": {"type": "sersic", "name": "source", "centre": [0.0, 0.0], "q": 0.7, "phi": 0, "intensity": 1.0,
                    "effective_radius": 0.2, "sersic_index": 1.0}}}]})";
  const Pipeline pipeline = Pipeline::from_json(io::parse_json(text, "chain.json"));
  const DatasetRef ref{&dataset, "mock", "0123"};
  RunOptions options;
  options.stop_after = "first";
  EXPECT_NO_THROW(check_pipeline_inputs(pipeline, ref, nullptr, options));
  options.stop_after.clear();
  try {
    check_pipeline_inputs(pipeline, ref, nullptr, options);
    FAIL() << "a stellar search without --stellar was accepted";
  } catch (const core::InputError& error) {
    EXPECT_NE(std::string(error.what()).find("chain.json[searches.stars]"), std::string::npos) << error.what();
  }
  // A mask radius inside the first pixel centre: named in the pipeline.
  const Pipeline tiny = Pipeline::from_json(io::parse_json(
      std::string(text).replace(text.find("0.9"), 3, "0.01"), "tiny.json"));
  options.stop_after = "first";
  try {
    check_pipeline_inputs(tiny, ref, nullptr, options);
    FAIL() << "a mask without pixels was accepted";
  } catch (const core::DataError& error) {
    EXPECT_NE(std::string(error.what()).find("tiny.json[likelihood.mask_radius]"), std::string::npos) << error.what();
  }
}

TEST(Pipeline, StellarPlaceholderBecomesSharedMassToLight) {
  const io::Json model = io::Json::parse(R"({"mass": [
      {"type": "stellar", "name": "stars", "mass_to_light": {"uniform": [0.8, 1.2]}},
      {"type": "shear", "gamma1": 0.0, "gamma2": 0.0}]})");
  const io::JsonDocument light = io::parse_json(R"({"mass": [
      {"type": "cored_sersic", "intensity": 0.44}, {"type": "cored_sersic", "intensity": 0.6},
      {"type": "cored_sersic", "intensity": 0.31}]})", "light.json");
  ASSERT_TRUE(has_stellar_placeholder(model));
  const io::Json out = expand_stellar(model, io::JsonNode(light));
  ASSERT_EQ(out["mass"].size(), 4u);
  EXPECT_EQ(out["mass"][0]["name"], "stars");
  EXPECT_TRUE(out["mass"][0]["mass_to_light"].contains("uniform"));
  EXPECT_EQ(out["mass"][2]["mass_to_light"]["same_as"], "stars.mass_to_light");
  EXPECT_EQ(out["mass"][3]["type"], "shear");
  EXPECT_FALSE(has_stellar_placeholder(out));
}

TEST(Pipeline, StellarPlaceholderTakesAnMgeOfTheLight) {
  // mge-fit's output as the stars: one profile with its own free Psi; other types are refused.
  const io::Json model = io::Json::parse(R"({"schema": "sublens/model", "version": 1,
      "redshifts": {"lens": 0.2, "source": 2.5}, "mass": [
      {"type": "stellar", "name": "stars", "mass_to_light": {"uniform": [0.8, 1.2]}}]})");
  const io::JsonDocument light = io::parse_json(R"({"mass": [{"type": "mge", "centre": [0.0, 0.0],
      "gaussians": [{"kappa0": 1.0, "sigma": 0.1, "q": 0.8, "phi": 10.0},
                    {"kappa0": 0.2, "sigma": 0.5, "q": 0.6, "phi": -20.0}]}]})", "mge-stars.json");
  const io::Json out = expand_stellar(model, io::JsonNode(light));
  ASSERT_EQ(out["mass"].size(), 1u);
  const auto parameterisation = model::ModelParameterisation::from_json(io::JsonNode(out, "model.json", ""));
  ASSERT_EQ(parameterisation.free_parameters().size(), 1u);
  EXPECT_EQ(parameterisation.free_parameters()[0].name, "stars.mass_to_light");
  std::vector<profiles::ProfileSpec> mass;
  const double psi = 1.1;
  parameterisation.mass_instance(&psi, mass);
  EXPECT_DOUBLE_EQ(mass[0].values.at("mass_to_light"), 1.1);
  const io::JsonDocument bad = io::parse_json(R"({"mass": [{"type": "sie", "einstein_radius": 1.0}]})", "x.json");
  EXPECT_THROW(expand_stellar(model, io::JsonNode(bad)), core::DataError);
}

TEST(Pipeline, ExternalPriorsComeFromTheGivenResultOnlyForTheNamedParameters) {
  // fit-smooth --external-priors (the decomposed pixelised mass search starts from the
  // parametric decomposed fit): the globbed parameters take Gaussian priors from the given
  // result's posterior (median, max(3 sd, floor), the original limits); others keep theirs,
  // and without the option the search keeps the chain's priors.
  const testing::ScratchDir scratch;
  const auto truth = io::parse_json(R"({"schema": "sublens/model", "version": 1,
    "redshifts": {"lens": 0.2, "source": 2.5},
    "mass": [{"type": "sie", "centre": [0.0, 0.0], "q": 0.8, "phi": 30, "einstein_radius": 0.8},
             {"type": "shear", "gamma1": 0.02, "gamma2": 0.0}],
    "source": {"type": "sersic", "centre": [0.05, 0.0], "q": 0.7, "phi": 0, "intensity": 1.0,
               "effective_radius": 0.2, "sersic_index": 1.0}})", "truth.json");
  imaging::SimulationSettings settings;
  settings.size = 30;
  settings.pixel_scale = 0.1;
  settings.peak_snr = 20.0;
  const imaging::Simulation mock =
      imaging::simulate(lensing::LensModel::from_json(io::JsonNode(truth)), settings, 3);
  const std::string text = R"({"schema": "sublens/pipeline", "version": 1, "likelihood": {"mask_radius": 1.4},
    "prior_passing": {"floors": {"shear.gamma*": 0.05}},
    "searches": [{"name": "mass", "external_priors": ["shear.*"],
      "sampler": {"live_points": 10, "dlogz": 5, "max_calls": 400},
      "model": {"schema": "sublens/model", "version": 1,
        "mass": [{"type": "sie", "name": "lens", "centre": [0.0, 0.0], "q": 0.8, "phi": 30,
                  "einstein_radius": {"uniform": [0.6, 1.0]}},
                 {"type": "shear", "name": "shear", "gamma1": {"uniform": [-0.2, 0.2]}, "gamma2": 0.0}],
        "source": {"type": "sersic", "name": "source", "centre": [0.05, 0.0], "q": 0.7, "phi": 0, "intensity": 1.0,
                   "effective_radius": 0.2, "sersic_index": 1.0}}}]})";
  const Pipeline pipeline = Pipeline::from_json(io::parse_json(text, "chain.json"));
  ASSERT_EQ(pipeline.searches[0].external_priors, std::vector<std::string>{"shear.*"});
  const std::string external = scratch.file("other-chain.json");
  io::write_json(external, io::Json::parse(R"({"schema": "sublens/result", "version": 1, "posterior": {
      "shear.gamma1": {"median": 0.03, "interval_68": [0.02, 0.04], "max_likelihood": 0.031},
      "lens.einstein_radius": {"median": 0.9, "interval_68": [0.89, 0.91], "max_likelihood": 0.9}}})"));
  const DatasetRef dataset{&mock.dataset, "mock", "0123"};
  RunOptions options;
  options.quiet = true;
  options.checkpoint_seconds = 1e9;

  // A file of another schema is refused before anything is written.
  const std::string truth_file = scratch.file("truth.json");
  io::write_json(truth_file, truth.root);
  options.external_priors = truth_file;
  EXPECT_THROW(check_pipeline_inputs(pipeline, dataset, nullptr, options), core::DataError);
  EXPECT_THROW(run_pipeline(pipeline, dataset, nullptr, options, scratch.file("refused-schema"), io::Provenance{}),
               core::DataError);
  EXPECT_FALSE(std::filesystem::exists(scratch.file("refused-schema")));

  options.external_priors = external;
  run_pipeline(pipeline, dataset, nullptr, options, scratch.file("with"), io::Provenance{});
  const auto with = io::read_json(scratch.file("with/mass.json")).root;
  const io::Json& gamma1 = with["model"]["mass"][1]["gamma1"];
  EXPECT_DOUBLE_EQ(gamma1["gaussian"][0].get<double>(), 0.03);
  EXPECT_DOUBLE_EQ(gamma1["gaussian"][1].get<double>(), 0.05);  // 3 x 0.01 < the floor
  EXPECT_DOUBLE_EQ(gamma1["limits"][1].get<double>(), 0.2);
  EXPECT_TRUE(with["model"]["mass"][0]["einstein_radius"].contains("uniform"));  // not globbed

  options.external_priors.clear();
  run_pipeline(pipeline, dataset, nullptr, options, scratch.file("without"), io::Provenance{});
  const auto without = io::read_json(scratch.file("without/mass.json")).root;
  EXPECT_TRUE(without["model"]["mass"][1]["gamma1"].contains("uniform"));

  // A result without any of the globbed parameters is refused, naming the file and the search.
  const std::string unrelated = scratch.file("unrelated.json");
  io::write_json(unrelated, io::Json::parse(R"({"schema": "sublens/result", "version": 1, "posterior": {
      "dark.kappa_s": {"median": 0.1, "interval_68": [0.09, 0.11], "max_likelihood": 0.1}}})"));
  options.external_priors = unrelated;
  try {
    run_pipeline(pipeline, dataset, nullptr, options, scratch.file("refused"), io::Provenance{});
    FAIL() << "a result without the external_priors parameters was accepted";
  } catch (const core::DataError& error) {
    EXPECT_NE(std::string(error.what()).find("unrelated.json"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("mass"), std::string::npos) << error.what();
  }
  EXPECT_FALSE(std::filesystem::exists(scratch.file("refused/mass.json")));
}

}  // namespace
}  // namespace sublens::pipeline
