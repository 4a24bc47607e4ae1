#include "pipeline/prior_passing.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "io/json.hpp"

namespace sublens::pipeline {
namespace {

TEST(PriorPassing, GaussianAtMedianWithThreeSigmaOrFloorAndOriginalLimits) {
  const io::Json uniform = io::Json::parse(R"({"uniform": [0.5, 1.5]})");
  // sigma 0.01 -> 3 sigma = 0.03 beats a 0.02 floor.
  io::Json passed = passed_prior(uniform, {1.2, 0.01, 1.21}, 0.02, 3.0);
  EXPECT_DOUBLE_EQ(passed["gaussian"][0].get<double>(), 1.2);
  EXPECT_DOUBLE_EQ(passed["gaussian"][1].get<double>(), 0.03);
  EXPECT_DOUBLE_EQ(passed["limits"][0].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(passed["limits"][1].get<double>(), 1.5);
  // A tight posterior falls back to the floor.
  passed = passed_prior(uniform, {1.2, 0.001, 1.2}, 0.02, 3.0);
  EXPECT_DOUBLE_EQ(passed["gaussian"][1].get<double>(), 0.02);
  // Gaussian priors keep their limits.
  passed = passed_prior(io::Json::parse(R"({"gaussian": [0, 0.3], "limits": [-1, 1]})"), {0.1, 0.05, 0.1}, 0, 3);
  EXPECT_DOUBLE_EQ(passed["limits"][1].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(passed["gaussian"][1].get<double>(), 0.15);
}

TEST(PriorPassing, RewritesMatchingNamesFixesAndKeepsFresh) {
  const io::Json model = io::Json::parse(R"({
    "mass": [{"type": "power_law", "name": "lens", "centre": [{"uniform": [-1, 1]}, 0.0],
              "einstein_radius": {"uniform": [0.5, 1.5]}, "slope": {"uniform": [1.5, 2.5]}},
             {"type": "shear", "gamma1": {"uniform": [-0.2, 0.2]}, "gamma2": 0.0}]})");
  std::map<std::string, PosteriorEstimate> previous = {
      {"lens.centre_x", {0.01, 0.002, 0.011}},
      {"lens.einstein_radius", {0.9, 0.01, 0.91}},
      {"lens.slope", {2.1, 0.05, 2.08}},
      {"mass[1].gamma1", {0.05, 0.01, 0.052}}};
  PriorPassingSettings settings;
  settings.floors = {{"*centre*", 0.05}};
  const io::Json out = pass_priors(model, previous, settings, {"mass[1].*"}, {"lens.slope"});
  EXPECT_DOUBLE_EQ(out["mass"][0]["centre"][0]["gaussian"][1].get<double>(), 0.05);  // floor
  EXPECT_DOUBLE_EQ(out["mass"][0]["centre"][1].get<double>(), 0.0);                 // fixed stays
  EXPECT_DOUBLE_EQ(out["mass"][0]["einstein_radius"]["gaussian"][0].get<double>(), 0.9);
  EXPECT_TRUE(out["mass"][0]["slope"].contains("uniform"));                          // fresh
  EXPECT_DOUBLE_EQ(out["mass"][1]["gamma1"]["fixed"].get<double>(), 0.052);         // fixed at max L
}

TEST(PriorPassing, RelativeFloorsScaleWithThePreviousMedianAndBadFloorsNameTheKey) {
  // PyAutoFit's width modifiers: the Einstein radius relative 0.25, the slopes absolute 0.2.
  const io::JsonDocument document = io::parse_json(R"({"schema": "sublens/prior-passing", "version": 1,
      "sigma_multiple": 3, "floors": {"*.einstein_radius": {"relative": 0.25}, "*slope": 0.2}})", "pp.json");
  const PriorPassingSettings settings = PriorPassingSettings::from_json(io::JsonNode(document));
  EXPECT_DOUBLE_EQ(settings.floor_for("lens.einstein_radius", 0.88), 0.22);
  EXPECT_DOUBLE_EQ(settings.floor_for("lens.einstein_radius", -0.88), 0.22);  // |median|
  EXPECT_DOUBLE_EQ(settings.floor_for("lens.inner_slope", 0.3), 0.2);
  EXPECT_DOUBLE_EQ(settings.floor_for("shear.gamma1", 0.3), 0.0);  // default_floor
  const io::Json model = io::Json::parse(R"({"mass": [{"type": "broken_power_law", "name": "lens",
      "einstein_radius": {"uniform": [0.5, 2]}, "inner_slope": {"uniform": [0, 0.5]}}]})");
  const std::map<std::string, PosteriorEstimate> previous = {{"lens.einstein_radius", {0.88, 0.001, 0.88}},
                                                             {"lens.inner_slope", {0.31, 0.004, 0.3}}};
  const io::Json out = pass_priors(model, previous, settings);
  EXPECT_DOUBLE_EQ(out["mass"][0]["einstein_radius"]["gaussian"][1].get<double>(), 0.22);
  EXPECT_DOUBLE_EQ(out["mass"][0]["inner_slope"]["gaussian"][1].get<double>(), 0.2);
  auto message = [](const std::string& text) -> std::string {
    try {
      PriorPassingSettings::from_json(io::JsonNode(io::parse_json(text, "pp.json")));
    } catch (const core::DataError& error) {
      return error.what();
    }
    return "no error";
  };
  EXPECT_NE(message(R"({"floors": {"*slope": -0.2}})").find("pp.json[floors.*slope]: a floor must be finite"),
            std::string::npos)
      << message(R"({"floors": {"*slope": -0.2}})");
  EXPECT_NE(message(R"({"floors": {"*slope": {"absolute": 0.2}}})").find("pp.json[floors.*slope.absolute]: unknown key"),
            std::string::npos)
      << message(R"({"floors": {"*slope": {"absolute": 0.2}}})");
  EXPECT_NE(message(R"({"sigma_multiple": 0})").find("pp.json[sigma_multiple]: must be positive"), std::string::npos);
}

TEST(PriorPassing, RecentredPriorsMoveGaussianMeansToThePointAndKeepWidthsAndLimits) {
  // The refine's macro priors centred on the start cell's maximum (subhalo_search run_refine).
  const io::Json model = io::Json::parse(R"({
    "mass": [{"type": "broken_power_law", "name": "lens",
              "centre": [{"gaussian": [0.01, 0.05], "limits": [-0.5, 0.5]}, {"gaussian": [0.02, 0.05], "limits": [-0.5, 0.5]}],
              "einstein_radius": {"gaussian": [0.91, 0.1], "limits": [0.5, 2.0]},
              "inner_slope": {"gaussian": [0.49, 0.006], "limits": [0.0, 0.5]},
              "outer_slope": {"uniform": [0.5, 1.5]}, "break_radius": 0.3},
             {"type": "shear", "name": "shear", "gamma1": {"gaussian": [-0.02, 0.05], "limits": [-0.2, 0.2]}}],
    "source": {"type": "cored_sersic", "name": "source", "radius_break": {"gaussian": [0.01, 0.003], "limits": [0, 0.1]}}})");
  const io::Json point = io::Json::parse(R"({"lens.centre_x": 0.012, "lens.einstein_radius": 0.905,
    "lens.inner_slope": 0.53, "lens.outer_slope": 1.2, "lens.break_radius": 0.25, "source.radius_break": 0.015,
    "subhalo.m200": 1e9})");
  const io::Json out = recentred_priors(model, point);
  const io::Json& lens = out["mass"][0];
  EXPECT_DOUBLE_EQ(lens["centre"][0]["gaussian"][0].get<double>(), 0.012);
  EXPECT_DOUBLE_EQ(lens["centre"][0]["gaussian"][1].get<double>(), 0.05);  // sigma kept
  EXPECT_DOUBLE_EQ(lens["centre"][1]["gaussian"][0].get<double>(), 0.02);  // not in the point: unchanged
  EXPECT_DOUBLE_EQ(lens["einstein_radius"]["gaussian"][0].get<double>(), 0.905);
  EXPECT_DOUBLE_EQ(lens["einstein_radius"]["limits"][1].get<double>(), 2.0);  // limits kept
  EXPECT_DOUBLE_EQ(lens["inner_slope"]["gaussian"][0].get<double>(), 0.5);  // clamped to its limit
  EXPECT_DOUBLE_EQ(lens["inner_slope"]["gaussian"][1].get<double>(), 0.006);
  EXPECT_EQ(lens["outer_slope"], model["mass"][0]["outer_slope"]);  // a uniform prior is not moved
  EXPECT_DOUBLE_EQ(lens["break_radius"].get<double>(), 0.3);        // nor a fixed value
  EXPECT_EQ(out["mass"][1], model["mass"][1]);                        // shear not in the point
  EXPECT_DOUBLE_EQ(out["source"]["radius_break"]["gaussian"][0].get<double>(), 0.015);
}

TEST(PriorPassing, ValuesTiedToAFixedParameterAreFixedWithIt) {
  // The decomposed chain's last source refit fixes the mass ("stars*"): stars_1's Psi, tied to
  // stars.mass_to_light, must be fixed to the same value (a tie needs a free target), while a tie
  // to a parameter that stays free is kept.
  const io::Json model = io::Json::parse(R"({"mass": [
      {"type": "cored_sersic", "name": "stars", "mass_to_light": {"uniform": [0.8, 1.2]}},
      {"type": "cored_sersic", "name": "stars_1", "mass_to_light": {"same_as": "stars.mass_to_light"}},
      {"type": "sersic", "name": "other", "mass_to_light": {"uniform": [0.5, 2.0]}},
      {"type": "sersic", "name": "other_1", "mass_to_light": {"same_as": "other.mass_to_light"}}]})");
  const std::map<std::string, PosteriorEstimate> previous = {{"stars.mass_to_light", {1.1, 0.02, 1.19}},
                                                             {"other.mass_to_light", {1.0, 0.1, 1.02}}};
  const io::Json out = pass_priors(model, previous, PriorPassingSettings{}, {"stars*"}, {});
  EXPECT_DOUBLE_EQ(out["mass"][0]["mass_to_light"]["fixed"].get<double>(), 1.19);
  EXPECT_DOUBLE_EQ(out["mass"][1]["mass_to_light"]["fixed"].get<double>(), 1.19);
  EXPECT_TRUE(out["mass"][2]["mass_to_light"].contains("gaussian"));
  EXPECT_EQ(out["mass"][3]["mass_to_light"]["same_as"], "other.mass_to_light");
}

TEST(PriorPassing, EstimatesReadSampledIntervalsAndCarriedWidths) {
  const io::Json result = io::Json::parse(R"({"posterior": {
    "a": {"median": 1.0, "interval_68": [0.8, 1.4], "max_likelihood": 1.1},
    "b": {"median": 2.0, "max_likelihood": 2.0, "sd_carried": 0.25, "sd_carried_from": "earlier"},
    "c": {"median": 3.0, "max_likelihood": 3.0}}})");
  io::Json readable = result;
  readable["posterior"].erase("c");
  const auto estimates = posterior_estimates(io::JsonNode(readable, "r.json"));
  EXPECT_DOUBLE_EQ(estimates.at("a").sigma, 0.3);
  EXPECT_DOUBLE_EQ(estimates.at("a").max_likelihood, 1.1);
  EXPECT_DOUBLE_EQ(estimates.at("b").sigma, 0.25);
  EXPECT_DOUBLE_EQ(estimates.at("b").median, 2.0);
  // An entry with neither a sampled interval nor a carried width is refused, naming it.
  try {
    posterior_estimates(io::JsonNode(result, "r.json"));
    FAIL() << "an entry without a width was read";
  } catch (const std::exception& error) {
    EXPECT_NE(std::string(error.what()).find("interval_68"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace sublens::pipeline
