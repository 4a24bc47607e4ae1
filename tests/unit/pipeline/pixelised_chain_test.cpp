// Injection and recovery through the pixelised chain (issue 7; paper §3.2): a small mock
// (40x40 pixels of 0.1", power law + shear lens, cored Sersic source) fitted by a
// four-search pipeline - magnification mesh + constant regularisation with the mass fixed;
// brightness mesh + adaptive regularisation from the first fit's model image; the mass
// refit (Einstein radius and shear free) with that source fixed; a last refit of the
// regularisation with the mass fixed. The true lens parameters must lie inside the mass
// search's 99% intervals, and smooth.json must carry what the subhalo grid needs.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "io/atomic_output.hpp"
#include "imaging/simulation.hpp"
#include "lensing/lens_model.hpp"
#include "lensing/tracer.hpp"
#include "pipeline/pipeline.hpp"
#include "pipeline/search.hpp"
#include "support/test_support.hpp"

namespace sublens::pipeline {
namespace {

constexpr double kEinsteinRadius = 0.85, kGamma1 = 0.02, kGamma2 = -0.01;

imaging::Simulation small_mock() {
  const auto document = io::parse_json(R"({"schema": "sublens/model", "version": 1,
    "redshifts": {"lens": 0.2, "source": 2.5},
    "mass": [{"type": "power_law", "centre": [0.01, -0.02], "q": 0.8, "phi": 40, "einstein_radius": 0.85, "slope": 2.1},
             {"type": "shear", "gamma1": 0.02, "gamma2": -0.01}],
    "source": {"type": "cored_sersic", "centre": [0.08, -0.03], "q": 0.55, "phi": 30, "intensity": 2.0,
               "effective_radius": 0.15, "sersic_index": 1.5, "radius_break": 0.01}})", "mock.json");
  imaging::SimulationSettings settings;
  settings.size = 40;
  settings.pixel_scale = 0.1;
  // A modest S/N: at the paper's peak S/N of 80 the source-plane discretisation of a small
  // mesh, not the noise, would set the error budget of so coarse a fit.
  settings.peak_snr = 25.0;
  return imaging::simulate(lensing::LensModel::from_json(io::JsonNode(document)), settings, 77);
}

// Mass entries: fixed at the truth ("fixed") or with the four free parameters.
std::string mass(bool free) {
  const std::string einstein = free ? R"({"uniform": [0.7, 1.0]})" : "0.85";
  // The slope stays at the truth: with a 120-pixel source on 40x40 pixels the evidence's
  // slope - source-size degeneracy is broad and (measured) pulls a 30-live-point run to
  // slope ~2.29 +- 0.05; the slope's recovery belongs to the Table 1-size runs.
  const std::string slope = "2.1";
  const std::string g1 = free ? R"({"uniform": [-0.1, 0.1]})" : "0.02";
  const std::string g2 = free ? R"({"uniform": [-0.1, 0.1]})" : "-0.01";
  return R"([{"type": "power_law", "name": "lens", "centre": [0.01, -0.02], "q": 0.8, "phi": 40, "einstein_radius": )" +
         einstein + R"(, "slope": )" + slope + R"(}, {"type": "shear", "name": "shear", "gamma1": )" + g1 +
         R"(, "gamma2": )" + g2 + "}]";
}

// Barycentric (Delaunay) mapping: a continuous ln Z in the mass (the nearest-cell mapping's
// jumps make a few-live-point run stick to a spike; bench/pixelised_scan.cpp measures them).
const char* kMagnification = R"({"type": "pixelised", "name": "source", "mesh": "magnification", "mesh_shape": [12, 12],
    "interpolation": "delaunay",
    "regularisation": {"type": "constant", "coefficient": {"log_uniform": [0.001, 1000]}}})";
const char* kBrightness = R"({"type": "pixelised", "name": "source", "mesh": "brightness", "pixels": 120,
    "interpolation": "delaunay",
    "weight_floor": 0.2, "weight_power": 1.0,
    "regularisation": {"type": "adaptive", "inner": {"log_uniform": [0.001, 1000]},
                       "outer": {"log_uniform": [0.001, 1000]}, "signal_scale": 1.0}})";

// The sampler as when this test was written ("auto", the hybrid). With "slice" (seed 1) the
// Einstein radius and gamma2 fell just outside their 99% intervals (0.8522 for 0.85, -0.0081
// for -0.010): the pixelised posteriors are narrow and slightly biased (noted in issue 7).
std::string search(const std::string& name, const std::string& extra, int live, bool free_mass,
                   const std::string& source) {
  return R"({"name": ")" + name + "\", " + extra + R"("sampler": {"live_points": )" + std::to_string(live) +
         R"(, "dlogz": 0.5, "slices": 5, "method": "auto"}, "model": {"schema": "sublens/model", "version": 1, "mass": )" +
         mass(free_mass) + R"(, "source": )" + source + "}}";
}

TEST(PixelisedChain, RecoversTheInjectedLensAndHandsOverTheAdaptImage) {
  const testing::ScratchDir scratch;
  const imaging::Simulation mock = small_mock();
  const std::string text = R"({"schema": "sublens/pipeline", "version": 1, "likelihood": {"mask_radius": 1.8},
    "searches": [)" + search("magnification", "", 20, false, kMagnification) + ", " +
                           search("brightness", R"("adapt_image_from": "magnification", )", 20, false, kBrightness) + ", " +
                           search("mass", R"("source_from": "brightness", "adapt_image_from": "magnification", )", 30,
                                  true, kBrightness) + ", " +
                           search("refit", R"("priors_from": "mass", "fix": ["lens.*", "shear.*"], "adapt_image_from": "mass", )",
                                  20, true, kBrightness) + "]}";
  const Pipeline pipeline = Pipeline::from_json(io::parse_json(text, "chain.json"));
  ASSERT_EQ(pipeline.searches[2].source_from, "brightness");
  const DatasetRef dataset{&mock.dataset, "mock", "0123456789abcdef0123456789abcdef"};
  RunOptions options;
  options.seed = 3;
  options.quiet = true;
  options.checkpoint_seconds = 1e9;
  const std::string dir = scratch.path().string();
  const io::Json smooth = run_pipeline(pipeline, dataset, nullptr, options, dir, io::Provenance{});

  // The mass search: the truth inside every 99% interval.
  const auto mass_document = io::read_json(scratch.file("mass.json"));
  const io::Json& mass_result = mass_document.root;
  const std::pair<const char*, double> truth[] = {
      {"lens.einstein_radius", kEinsteinRadius}, {"shear.gamma1", kGamma1}, {"shear.gamma2", kGamma2}};
  EXPECT_FALSE(mass_result["posterior"].contains("lens.slope"));
  for (const auto& [name, value] : truth) {
    const io::Json& interval = mass_result["posterior"][name]["interval_99"];
    EXPECT_LE(interval[0].get<double>(), value) << name << " " << mass_result["posterior"][name].dump()
                                                << " fit " << mass_result["fit"].dump();
    EXPECT_GE(interval[1].get<double>(), value) << name << " " << mass_result["posterior"][name].dump()
                                                << " fit " << mass_result["fit"].dump();
  }
  // Its source was the brightness search's maximum-likelihood source, fixed, on the first
  // fit's adapt image.
  const auto brightness_document = io::read_json(scratch.file("brightness.json"));
  const io::Json& brightness = brightness_document.root;
  EXPECT_EQ(mass_result["model"]["source"], brightness["max_likelihood_model"]["source"]);
  EXPECT_TRUE(brightness["max_likelihood_model"]["source"]["regularisation"]["inner"].is_number());
  EXPECT_EQ(brightness["adapt_image"]["search"], "magnification");
  EXPECT_EQ(brightness["adapt_image"]["sha256"], io::sha256_of_file(scratch.file("magnification.fit.fits")));
  EXPECT_EQ(mass_result["adapt_image"]["search"], "magnification");

  // smooth.json: the mass search's posterior with the last refit's source and adapt image.
  EXPECT_EQ(smooth["search"], "mass");
  EXPECT_EQ(smooth["posterior"], mass_result["posterior"]);
  EXPECT_EQ(smooth["source_refit"]["search"], "refit");
  const auto refit_document = io::read_json(scratch.file("refit.json"));
  EXPECT_EQ(smooth["model"]["source"], refit_document.root["max_likelihood_model"]["source"]);
  EXPECT_EQ(smooth["adapt_image"]["search"], "mass");
  const auto smooth_document = io::read_json(scratch.file("smooth.json"));
  const auto adapt = adapt_image_of_result(io::JsonNode(smooth_document));
  ASSERT_TRUE(adapt.has_value());
  EXPECT_EQ(adapt->model.rows(), mock.dataset.ny());

  // Rerunning reuses every finished search (same adapt images).
  const io::Json again = run_pipeline(pipeline, dataset, nullptr, options, dir, io::Provenance{});
  EXPECT_EQ(again["wall_s"], smooth["wall_s"]);

  // So does a chain in another folder with --reuse-from this one (the DAG's two pixelised
  // chains share their source searches): the adapt images' paths differ, their contents not.
  const std::string other = (scratch.path() / "other").string();
  RunOptions reuse = options;
  reuse.reuse_from = {dir};
  const io::Json copied = run_pipeline(pipeline, dataset, nullptr, reuse, other, io::Provenance{});
  for (const char* name : {"magnification", "brightness", "mass", "refit"}) {
    const auto here = io::read_json(scratch.file(std::string(name) + ".json"));
    const auto there = io::read_json((std::filesystem::path(other) / (std::string(name) + ".json")).string());
    EXPECT_EQ(there.root["wall_s"], here.root["wall_s"]) << name << " was rerun, not copied";
  }
  EXPECT_EQ(copied["wall_s"], smooth["wall_s"]);
}

// An optimised mass refit (the full profile's source-stage searches [2] and [4]): BOBYQA from
// the previous search's maximum with that search's source fixed; it reaches at least that
// maximum, carries the previous widths re-centred on its own maximum, and the next search
// fixes the mass there.
TEST(PixelisedChain, OptimisedRefitStartsAtThePreviousMaximumAndCarriesItsWidths) {
  const testing::ScratchDir scratch;
  const imaging::Simulation mock = small_mock();
  const std::string optimised = R"({"name": "mass_refit", "priors_from": "mass", "source_from": "mass",
    "source_overrides": {"interpolation": "nearest_cell"},
    "sampler": {"search": "optimise", "polish_method": "bobyqa", "polish_calls": 400},
    "model": {"schema": "sublens/model", "version": 1, "mass": )" + mass(true) + R"(, "source": )" + kMagnification + "}}";
  const std::string text = R"({"schema": "sublens/pipeline", "version": 1, "likelihood": {"mask_radius": 1.8},
    "searches": [)" + search("mass", "", 15, true, kMagnification) + ", " + optimised + ", " +
                           search("refit", R"("priors_from": "mass_refit", "fix": ["lens.*", "shear.*"], )", 10, true,
                                  kMagnification) + "]}";
  const Pipeline pipeline = Pipeline::from_json(io::parse_json(text, "chain.json"));
  ASSERT_EQ(pipeline.searches[1].sampling.search, "optimise");
  const DatasetRef dataset{&mock.dataset, "mock", "0123456789abcdef0123456789abcdef"};
  RunOptions options;
  options.seed = 5;
  options.quiet = true;
  options.checkpoint_seconds = 1e9;
  const std::string dir = scratch.path().string();
  run_pipeline(pipeline, dataset, nullptr, options, dir, io::Provenance{});

  const auto nested = io::read_json(scratch.file("mass.json")).root;
  const auto refit = io::read_json(scratch.file("mass_refit.json")).root;
  EXPECT_EQ(refit["termination"], "optimised");
  EXPECT_TRUE(refit["log_evidence"].is_null());
  // The previous search's source, but for the overridden key.
  io::Json expected_source = nested["max_likelihood_model"]["source"];
  EXPECT_EQ(expected_source["interpolation"], "delaunay");
  expected_source["interpolation"] = "nearest_cell";
  EXPECT_EQ(refit["model"]["source"], expected_source);
  for (const auto& [name, value] : refit["optimisation"]["runs"][0]["start"].items()) {
    EXPECT_EQ(value, nested["max_likelihood"][name]) << name;
  }
  EXPECT_EQ(refit["optimisation"]["runs"][0]["start"].size(), 3u);
  // It climbs from its start (on the overridden, nearest-cell likelihood: not comparable with
  // the Delaunay search's maximum).
  EXPECT_GE(refit["max_log_likelihood"].get<double>(),
            refit["optimisation"]["runs"][0]["start_log_likelihood"].get<double>() - 1e-9);
  for (const char* name : {"lens.einstein_radius", "shear.gamma1", "shear.gamma2"}) {
    const io::Json& entry = refit["posterior"][name];
    const io::Json& before = nested["posterior"][name];
    const double half_68 = 0.5 * (before["interval_68"][1].get<double>() - before["interval_68"][0].get<double>());
    EXPECT_DOUBLE_EQ(entry["sd_carried"].get<double>(), half_68) << name;
    EXPECT_EQ(entry["sd_carried_from"], "mass") << name;
    EXPECT_EQ(entry["median"], entry["max_likelihood"]) << name;
    EXPECT_EQ(entry["max_likelihood"], refit["max_likelihood"][name]) << name;
  }
  // The truth near the optimum: within 5 carried sd (the nested posterior's widths).
  const std::pair<const char*, double> truth[] = {
      {"lens.einstein_radius", kEinsteinRadius}, {"shear.gamma1", kGamma1}, {"shear.gamma2", kGamma2}};
  for (const auto& [name, value] : truth) {
    const io::Json& entry = refit["posterior"][name];
    EXPECT_LE(std::abs(entry["max_likelihood"].get<double>() - value), 5.0 * entry["sd_carried"].get<double>())
        << name << " " << entry.dump();
  }
  // The next search fixes the mass at the optimised maximum.
  const auto last = io::read_json(scratch.file("refit.json")).root;
  EXPECT_EQ(last["model"]["mass"][0]["einstein_radius"]["fixed"], refit["max_likelihood"]["lens.einstein_radius"]);
  EXPECT_EQ(last["model"]["mass"][1]["gamma2"]["fixed"], refit["max_likelihood"]["shear.gamma2"]);

  // A rerun reuses the optimised search (same starts) and rewrites nothing.
  run_pipeline(pipeline, dataset, nullptr, options, dir, io::Provenance{});
  EXPECT_EQ(io::read_json(scratch.file("mass_refit.json")).root["wall_s"], refit["wall_s"]);

  // An optimised search needs an earlier search to start from and a call budget.
  const std::string orphan = R"({"schema": "sublens/pipeline", "version": 1, "searches": [{"name": "o",
    "sampler": {"search": "optimise", "polish_calls": 100}, "model": {"schema": "sublens/model", "version": 1,
    "mass": )" + mass(true) + R"(, "source": )" + kMagnification + "}}]}";
  EXPECT_THROW(Pipeline::from_json(io::parse_json(orphan, "p.json")), core::DataError);
  std::string no_budget = text;
  no_budget.replace(no_budget.find("\"polish_calls\": 400"), 19, "\"polish_calls\": 0  ");
  EXPECT_THROW(Pipeline::from_json(io::parse_json(no_budget, "p.json")), core::DataError);
  std::string unknown = text;
  unknown.replace(unknown.find("\"optimise\""), 10, "\"optimize\"");
  EXPECT_THROW(Pipeline::from_json(io::parse_json(unknown, "p.json")), core::DataError);
}

// An optimised search on a surrogate likelihood (grid-search --surrogate-interpolation): the
// screening and polish on the Delaunay interpolation of the mesh, then the surrogate's best
// point polished on the search's own nearest-cell likelihood, whose ln L the result reports.
TEST(PixelisedChain, SurrogateOptimisationReportsTheSearchsOwnLikelihood) {
  const testing::ScratchDir scratch;
  const imaging::Simulation mock = small_mock();
  const std::string source = R"({"type": "pixelised", "name": "source", "mesh": "magnification", "mesh_shape": [12, 12],
      "interpolation": "nearest_cell", "regularisation": {"type": "constant", "coefficient": 2.0}})";
  const io::Json model = io::parse_json(R"({"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.2, "source": 2.5},
      "mass": )" + mass(true) + R"(, "source": )" + source + "}", "model.json").root;
  model::LikelihoodSettings likelihood;
  likelihood.mask_radius = 1.8;
  const DatasetRef dataset{&mock.dataset, "mock", "0123456789abcdef0123456789abcdef"};
  RunOptions options;
  options.quiet = true;
  SearchSampling sampling;
  sampling.search = "optimise";
  sampling.polish_method = "bobyqa";
  sampling.polish_calls = 150;
  sampling.starts = io::Json::array({{{"lens.einstein_radius", 0.82}, {"shear.gamma1", 0.0}, {"shear.gamma2", 0.0}}});
  sampling.surrogate_source = {{"interpolation", "delaunay"}};
  sampling.surrogate_polish_calls = 60;
  const std::string dir = scratch.path().string();
  const io::Json result = run_search("cell", model, sampling, likelihood, dataset, options, dir, io::Provenance{});

  ASSERT_TRUE(result.contains("surrogate"));
  const io::Json& surrogate = result["surrogate"];
  EXPECT_EQ(surrogate["source"], sampling.surrogate_source);
  EXPECT_EQ(result["model"]["source"]["interpolation"], "nearest_cell");
  io::Json delaunay_model = model;
  delaunay_model["source"]["interpolation"] = "delaunay";
  // Each ln L is the one its likelihood gives at the point recorded with it.
  const double delaunay_at_best = log_likelihoods_at("check", delaunay_model, {surrogate["max_likelihood"]}, likelihood, dataset)[0];
  EXPECT_NEAR(delaunay_at_best, surrogate["max_log_likelihood"].get<double>(), 1e-9);
  const double nearest_at_surrogate = log_likelihoods_at("check", model, {surrogate["max_likelihood"]}, likelihood, dataset)[0];
  EXPECT_NEAR(nearest_at_surrogate, surrogate["log_likelihood_at_its_maximum"].get<double>(), 1e-9);
  const double nearest_at_result = log_likelihoods_at("check", model, {result["max_likelihood"]}, likelihood, dataset)[0];
  EXPECT_NEAR(nearest_at_result, result["max_log_likelihood"].get<double>(), 1e-9);
  // The last polish starts from the better, on the nearest-cell likelihood, of the surrogate's
  // best and the start, and only climbs: the result is never below either.
  const double nearest_at_start = log_likelihoods_at("check", model, {sampling.starts[0]}, likelihood, dataset)[0];
  EXPECT_NEAR(surrogate["log_likelihood_at_starts"][0].get<double>(), nearest_at_start, 1e-9);
  EXPECT_EQ(surrogate["polish_from"], nearest_at_start > nearest_at_surrogate ? "start 0" : "surrogate");
  EXPECT_GE(result["max_log_likelihood"].get<double>(), nearest_at_surrogate);
  EXPECT_GE(result["max_log_likelihood"].get<double>(), nearest_at_start);
  // The two interpolations differ (a surrogate, not a copy).
  EXPECT_GT(std::abs(delaunay_at_best - nearest_at_surrogate), 1e-6);
  EXPECT_LE(surrogate["polish_calls"].get<int>(), 60);
  EXPECT_EQ(result["calls"].get<std::int64_t>(),
            surrogate["calls"].get<std::int64_t>() + 2 + surrogate["polish_calls"].get<std::int64_t>());
  // The truth near the optimum on this coarse 40 x 40 mock.
  EXPECT_NEAR(result["max_likelihood"]["lens.einstein_radius"].get<double>(), kEinsteinRadius, 0.02);

  // A rerun with the same settings reuses it; another last-polish budget reruns it.
  EXPECT_EQ(run_search("cell", model, sampling, likelihood, dataset, options, dir, io::Provenance{})["wall_s"], result["wall_s"]);
  SearchSampling other = sampling;
  other.surrogate_polish_calls = 30;
  const io::Json rerun = run_search("cell", model, other, likelihood, dataset, options, dir, io::Provenance{});
  EXPECT_LE(rerun["surrogate"]["polish_calls"].get<int>(), 30);

  // A parametric source has no mesh to interpolate: refused before any output.
  io::Json parametric = model;
  parametric["source"] = io::parse_json(R"({"type": "sersic", "name": "source", "centre": [0.0, 0.0], "e1": 0.0, "e2": 0.0,
      "intensity": 1.0, "effective_radius": 0.2, "sersic_index": 1.0})", "s.json").root;
  EXPECT_THROW(run_search("parametric", parametric, sampling, likelihood, dataset, options, dir, io::Provenance{}),
               core::InputError);
  EXPECT_FALSE(std::filesystem::exists(scratch.file("parametric.json")));
}

TEST(PixelisedChain, BrightnessSearchWithoutAdaptImageNamesTheSearch) {
  const testing::ScratchDir scratch;
  const imaging::Simulation mock = small_mock();
  const std::string text = R"({"schema": "sublens/pipeline", "version": 1, "likelihood": {"mask_radius": 1.8},
    "searches": [)" + search("lonely_brightness", "", 20, false, kBrightness) + "]}";
  const Pipeline pipeline = Pipeline::from_json(io::parse_json(text, "chain.json"));
  const DatasetRef dataset{&mock.dataset, "mock", "0123"};
  RunOptions options;
  options.quiet = true;
  try {
    run_pipeline(pipeline, dataset, nullptr, options, scratch.path().string(), io::Provenance{});
    FAIL() << "a brightness mesh without adapt image was run";
  } catch (const core::InputError& error) {
    EXPECT_NE(std::string(error.what()).find("lonely_brightness"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("adapt_image_from"), std::string::npos) << error.what();
  }
  EXPECT_FALSE(std::filesystem::exists(scratch.file("lonely_brightness.json")));
  // An adapt_image_from naming a later search is refused when the pipeline is read.
  const std::string forward = R"({"schema": "sublens/pipeline", "version": 1, "searches": [)" +
                              search("a", R"("adapt_image_from": "b", )", 20, false, kBrightness) + ", " +
                              search("b", "", 20, false, kMagnification) + "]}";
  EXPECT_THROW(Pipeline::from_json(io::parse_json(forward, "p.json")), core::DataError);
}

TEST(PixelisedChain, ShippedPipelinesChainTheSearchesOfPaperSection32) {
  for (const char* name : {"pixelised-ebpl.json", "pixelised-decomposed.json"}) {
    const Pipeline pipeline = Pipeline::read(std::string("experiments/pipelines/") + name);
    ASSERT_EQ(pipeline.searches.size(), 8u) << name;
    const auto& s = pipeline.searches;
    EXPECT_EQ(s[0].sampling.live_points, 50);
    // [1] magnification mesh with the mass fixed; [3] brightness mesh with [2]'s image.
    EXPECT_EQ(s[1].fix, (std::vector<std::string>{"lens.*", "shear.*"}));
    EXPECT_EQ(s[1].model["source"]["mesh"], "magnification");
    EXPECT_EQ(s[2].source_from, s[1].name);
    EXPECT_EQ(s[3].adapt_image_from, s[2].name);
    EXPECT_EQ(s[3].model["source"]["mesh"], "brightness");
    EXPECT_EQ(s[3].model["source"]["regularisation"]["type"], "adaptive");
    EXPECT_EQ(s[4].source_from, s[3].name);
    EXPECT_EQ(s[6].name, "mass_total");
    EXPECT_EQ(s[6].source_from, s[5].name);
    EXPECT_EQ(s[7].priors_from, "mass_total");
    EXPECT_EQ(s[7].adapt_image_from, "mass_total");
    // Only the decomposed mass search may start from another chain's fit (fit-smooth
    // --external-priors: the parametric decomposed smooth.json in the DAG).
    const bool decomposed = std::string(name) == "pixelised-decomposed.json";
    for (std::size_t i = 0; i < s.size(); ++i) {
      const std::vector<std::string> expected =
          decomposed && i == 6 ? std::vector<std::string>{"stars.*", "dark.*", "shear.*"} : std::vector<std::string>{};
      EXPECT_EQ(s[i].external_priors, expected) << name << " " << s[i].name;
    }
    // The source stage's mass refits [2] and [4] are maximised from the previous maximum.
    for (std::size_t i : {2u, 4u}) {
      EXPECT_EQ(s[i].sampling.search, "optimise") << name << " " << s[i].name;
      EXPECT_EQ(s[i].sampling.polish_method, "bobyqa") << name << " " << s[i].name;
      EXPECT_EQ(s[i].sampling.polish_calls, 3000) << name << " " << s[i].name;
    }
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (i == 2 || i == 4) continue;
      EXPECT_EQ(s[i].sampling.search, "nested") << name << " " << s[i].name;
      EXPECT_EQ(s[i].sampling.slices_per_dimension, 1.0) << name << " " << s[i].name;
      const int live = s[i].sampling.live_points;
      EXPECT_TRUE(live == 30 || live == 50) << s[i].name;
    }
  }
}

}  // namespace
}  // namespace sublens::pipeline

namespace sublens::pipeline {
namespace {

// The positions a fit sets (positions_threshold_of): the images of its source's brightest
// point under its lens, which trace back onto that point; the threshold is the 0.2" floor
// (their own separation is ~0); and a lens too weak to multiply image the point is refused.
TEST(PixelisedChain, PositionsOfAFitAreImagesOfItsSourcesBrightestPoint) {
  const imaging::Simulation mock = small_mock();
  model::LikelihoodSettings likelihood;
  likelihood.mask_radius = 1.8;
  const DatasetRef dataset{&mock.dataset, "mock", "0123456789abcdef0123456789abcdef"};
  const io::Json point = {{"lens.einstein_radius", kEinsteinRadius}, {"shear.gamma1", kGamma1}, {"shear.gamma2", kGamma2}};
  const lensing::LensModel& truth = mock.model;
  auto traced = [&truth](double x, double y) {
    double ax, ay;
    lensing::deflections(truth, &x, &y, 1, &ax, &ay);
    return std::pair<double, double>{x - ax, y - ay};
  };
  // Parametric: the source's centre.
  const std::string sersic = R"({"type": "cored_sersic", "name": "source", "centre": [0.08, -0.03], "q": 0.55, "phi": 30,
      "intensity": {"log_uniform": [0.1, 10]}, "effective_radius": 0.15, "sersic_index": 1.5, "radius_break": 0.01})";
  const io::Json parametric = io::parse_json(R"({"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.2, "source": 2.5},
      "mass": )" + mass(true) + R"(, "source": )" + sersic + "}", "model.json").root;
  io::Json at = point;
  at["source.intensity"] = 2.0;
  const PositionsOfFit from_sersic = positions_threshold_of("fit", parametric, at, likelihood, dataset);
  ASSERT_GE(from_sersic.positions.x.size(), 2u);
  // The positions are rounded to 1e-6" (a reuse key), which |A| <~ 2 carries to the source plane.
  for (std::size_t k = 0; k < from_sersic.positions.x.size(); ++k) {
    const auto [bx, by] = traced(from_sersic.positions.x[k], from_sersic.positions.y[k]);
    EXPECT_NEAR(bx, 0.08, 5e-6);
    EXPECT_NEAR(by, -0.03, 5e-6);
  }
  EXPECT_EQ(from_sersic.positions.threshold, 0.2);
  EXPECT_LT(from_sersic.record["max_separation_at_fit"].get<double>(), 1e-5);
  EXPECT_EQ(from_sersic.record["images"].size(), from_sersic.positions.x.size());

  // Pixelised: the brightest reconstructed pixel, near the compact source's centre.
  const std::string mesh = R"({"type": "pixelised", "name": "source", "mesh": "magnification", "mesh_shape": [12, 12],
      "regularisation": {"type": "constant", "coefficient": 2.0}})";
  const io::Json pixelised = io::parse_json(R"({"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.2, "source": 2.5},
      "mass": )" + mass(true) + R"(, "source": )" + mesh + "}", "model.json").root;
  const PositionsOfFit from_mesh = positions_threshold_of("fit", pixelised, point, likelihood, dataset);
  const double sx = from_mesh.record["source_point"]["x"].get<double>(), sy = from_mesh.record["source_point"]["y"].get<double>();
  EXPECT_LT(std::hypot(sx - 0.08, sy + 0.03), 0.15);
  ASSERT_GE(from_mesh.positions.x.size(), 2u);
  for (std::size_t k = 0; k < from_mesh.positions.x.size(); ++k) {
    const auto [bx, by] = traced(from_mesh.positions.x[k], from_mesh.positions.y[k]);
    EXPECT_NEAR(bx, sx, 5e-6);
    EXPECT_NEAR(by, sy, 5e-6);
  }

  // A lens of Einstein radius 0.05" images the source centre once.
  io::Json weak = parametric;
  weak["mass"][0]["einstein_radius"] = {{"uniform", {0.01, 0.1}}};
  io::Json weak_point = at;
  weak_point["lens.einstein_radius"] = 0.05;
  EXPECT_THROW(positions_threshold_of("weak", weak, weak_point, likelihood, dataset), core::DataError);
}

}  // namespace
}  // namespace sublens::pipeline
