// The grid search's base model and its input checks (lib/pipeline/subhalo_search.hpp): the
// second-subhalo search's base is the refine search's model with every prior passed from the
// refine posterior (paper §5.2.2); bad inputs are refused before anything runs.
#include "pipeline/subhalo_search.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "model/mock_dataset.hpp"

namespace sublens::pipeline {
namespace {

// A posterior entry with a 68% interval of +-sigma about the median.
io::Json entry(double median, double sigma) {
  return {{"median", median}, {"interval_68", {median - sigma, median + sigma}},
          {"interval_99", {median - 3 * sigma, median + 3 * sigma}}, {"max_likelihood", median}};
}

io::Json smooth_result(const std::string& sha) {
  io::Json smooth = io::Json::parse(R"({"schema": "sublens/result", "version": 1,
    "model": {"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.2, "source": 2.5},
      "mass": [{"type": "sie", "name": "lens", "centre": [0.0, 0.0],
                "e1": {"uniform": [-0.5, 0.5]}, "e2": 0.0, "einstein_radius": {"uniform": [0.5, 1.5]}}],
      "source": {"type": "sersic", "name": "source", "centre": [0.0, 0.0], "e1": 0.0, "e2": 0.0,
                 "intensity": 1.0, "effective_radius": 0.2, "sersic_index": 1.0}},
    "likelihood": {"mask_radius": 1.5, "sub_grid": 1},
    "prior_passing": {"sigma_multiple": 3.0, "floors": {"lens.einstein_radius": 0.05}, "default_floor": 0.0}})");
  smooth["dataset"] = {{"path", "d.fits"}, {"sha256", sha}};
  smooth["posterior"] = {{"lens.e1", entry(0.1, 0.01)}, {"lens.einstein_radius", entry(0.9, 0.001)}};
  return smooth;
}

// A refine result as run_refine writes it: its search's model (macro + "subhalo") and posterior.
io::Json refine_result(const io::Json& smooth, const std::string& sha) {
  const PriorPassingSettings passing;
  io::Json model = macro_model(io::JsonNode(smooth, "smooth.json"), passing);
  const GridSpec grid;
  model = with_extra_mass(model, subhalo_profile_refine(grid, 0.8, 0.1, 0.5, 2.0));
  io::Json refine = io::make_document(kRefineSchema, 1);
  refine["dataset"] = {{"path", "d.fits"}, {"sha256", sha}};
  refine["subhalo_name"] = "subhalo";
  refine["posterior"] = io::Json::object();
  refine["search"] = {{"model", model},
                      {"posterior", {{"lens.e1", entry(0.12, 0.002)}, {"lens.einstein_radius", entry(0.95, 0.004)},
                                     {"subhalo.centre_x", entry(0.81, 0.02)}, {"subhalo.centre_y", entry(0.12, 0.03)},
                                     {"subhalo.m200", entry(5e9, 1e9)}}}};
  return refine;
}

class GridBaseTest : public ::testing::Test {
 protected:
  // 40 pixels of 0.05": half-size 1".
  imaging::Simulation mock = model::testing::small_mock(2, 40);
  DatasetRef ref{&mock.dataset, "d.fits", std::string(64, 'a')};
  SubhaloSearchSettings settings = [] {
    SubhaloSearchSettings s;
    s.grid.cells_per_side = 3;
    s.grid.half_extent = 0.9;
    return s;
  }();
};

TEST(SubhaloNames, NextNameCountsTheModelsSubhaloes) {
  io::Json model = io::Json::parse(R"({"mass": [{"type": "sie", "name": "lens"}, {"type": "shear"}]})");
  EXPECT_EQ(next_subhalo_name(model), "subhalo");
  model = with_extra_mass(model, {{"type", "nfw_m200"}, {"name", "subhalo"}});
  EXPECT_EQ(next_subhalo_name(model), "subhalo_2");
  model = with_extra_mass(model, {{"type", "nfw_m200"}, {"name", "subhalo_2"}});
  EXPECT_EQ(next_subhalo_name(model), "subhalo_3");
  // A profile merely containing the word is not a subhalo of the search.
  EXPECT_EQ(next_subhalo_name(io::Json::parse(R"({"mass": [{"type": "sie", "name": "nosubhalo"}]})")), "subhalo");
}

TEST_F(GridBaseTest, PlainGridPassesTheSmoothPriors) {
  const io::Json smooth = smooth_result(ref.sha256);
  const GridBase base = grid_base(io::JsonNode(smooth, "smooth.json"), nullptr, settings, ref);
  EXPECT_EQ(base.subhalo_name, "subhalo");
  EXPECT_TRUE(base.first_subhalo.is_null());
  EXPECT_DOUBLE_EQ(base.likelihood.mask_radius, 1.5);
  const io::Json& lens = base.model["mass"][0];
  // sigma = max(3 x 0.001, floor 0.05) about the median, inside the original [0.5, 1.5].
  EXPECT_DOUBLE_EQ(lens["einstein_radius"]["gaussian"][0].get<double>(), 0.9);
  EXPECT_DOUBLE_EQ(lens["einstein_radius"]["gaussian"][1].get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(lens["einstein_radius"]["limits"][1].get<double>(), 1.5);
  EXPECT_NEAR(lens["e1"]["gaussian"][1].get<double>(), 0.03, 1e-12);
  EXPECT_EQ(base.model["mass"].size(), 1u);
}

// grid-search --source-interpolation: the cells and baseline of a pixelised smooth fit on the
// other interpolation of the same mesh; every other source key and the passed priors unchanged.
TEST_F(GridBaseTest, SourceOverridesSetThePixelisedSourcesInterpolation) {
  io::Json smooth = smooth_result(ref.sha256);
  smooth["model"]["source"] = io::Json::parse(R"({"type": "pixelised", "mesh": "magnification",
      "mesh_shape": [12, 12], "interpolation": "nearest_cell",
      "regularisation": {"type": "constant", "coefficient": 2.0}})");
  SubhaloSearchSettings delaunay = settings;
  delaunay.source_overrides = {{"interpolation", "delaunay"}};
  const GridBase base = grid_base(io::JsonNode(smooth, "smooth.json"), nullptr, delaunay, ref);
  EXPECT_EQ(base.model["source"]["interpolation"], "delaunay");
  EXPECT_EQ(base.model["source"]["mesh_shape"], smooth["model"]["source"]["mesh_shape"]);
  EXPECT_EQ(base.model["source"]["regularisation"], smooth["model"]["source"]["regularisation"]);
  EXPECT_DOUBLE_EQ(base.model["mass"][0]["einstein_radius"]["gaussian"][1].get<double>(), 0.05);
  // Without overrides the smooth fit's interpolation is kept.
  const GridBase plain = grid_base(io::JsonNode(smooth, "smooth.json"), nullptr, settings, ref);
  EXPECT_EQ(plain.model["source"]["interpolation"], "nearest_cell");
  // A parametric source has no mesh to interpolate: refused, naming the source type.
  try {
    grid_base(io::JsonNode(smooth_result(ref.sha256), "smooth.json"), nullptr, delaunay, ref);
    FAIL() << "a parametric source was given a source override";
  } catch (const core::DataError& e) {
    EXPECT_NE(std::string(e.what()).find("pixelised"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sersic"), std::string::npos) << e.what();
  }
  // So is a surrogate likelihood (--surrogate-interpolation); a pixelised one keeps the model.
  SubhaloSearchSettings surrogate = settings;
  surrogate.surrogate_source = {{"interpolation", "delaunay"}};
  EXPECT_EQ(grid_base(io::JsonNode(smooth, "smooth.json"), nullptr, surrogate, ref).model["source"]["interpolation"],
            "nearest_cell");
  try {
    grid_base(io::JsonNode(smooth_result(ref.sha256), "smooth.json"), nullptr, surrogate, ref);
    FAIL() << "a parametric source was given a surrogate";
  } catch (const core::DataError& e) {
    EXPECT_NE(std::string(e.what()).find("surrogate"), std::string::npos) << e.what();
  }
}

TEST_F(GridBaseTest, SecondSubhaloBaseKeepsTheFirstWithPassedPriors) {
  const io::Json smooth = smooth_result(ref.sha256);
  const io::Json refine = refine_result(smooth, ref.sha256);
  const io::JsonNode refine_node(refine, "refine.json");
  const GridBase base = grid_base(io::JsonNode(smooth, "smooth.json"), &refine_node, settings, ref);
  EXPECT_EQ(base.subhalo_name, "subhalo_2");
  EXPECT_EQ(base.first_subhalo["refine"], "refine.json");
  ASSERT_EQ(base.model["mass"].size(), 2u);
  const io::Json& first = base.model["mass"][1];
  EXPECT_EQ(first["name"], "subhalo");
  // Centre: Gaussian at the refine median, sigma 3 x 0.02 (no floor), the refine prior's limits.
  EXPECT_DOUBLE_EQ(first["centre"][0]["gaussian"][0].get<double>(), 0.81);
  EXPECT_NEAR(first["centre"][0]["gaussian"][1].get<double>(), 0.06, 1e-12);
  EXPECT_DOUBLE_EQ(first["centre"][0]["limits"][0].get<double>(), -2.0);
  EXPECT_NEAR(first["centre"][1]["gaussian"][1].get<double>(), 0.09, 1e-12);
  // Mass: Gaussian at 5e9 with sigma 3e9, limited to the grid's [1e6, 1e11].
  EXPECT_DOUBLE_EQ(first["m200"]["gaussian"][0].get<double>(), 5e9);
  EXPECT_NEAR(first["m200"]["gaussian"][1].get<double>(), 3e9, 1e-3);
  EXPECT_DOUBLE_EQ(first["m200"]["limits"][1].get<double>(), 1e11);
  // The macro priors come from the refine posterior, not the smooth one.
  EXPECT_DOUBLE_EQ(base.model["mass"][0]["einstein_radius"]["gaussian"][0].get<double>(), 0.95);
  EXPECT_DOUBLE_EQ(base.model["mass"][0]["e1"]["gaussian"][0].get<double>(), 0.12);
  // A cell of the second grid adds "subhalo_2" after the first.
  const io::Json cell = with_extra_mass(base.model, subhalo_profile_for_cell(settings.grid, cell_bounds(settings.grid, 4),
                                                                             base.subhalo_name));
  EXPECT_EQ(cell["mass"][2]["name"], "subhalo_2");
  EXPECT_DOUBLE_EQ(cell["mass"][2]["centre"][0]["uniform"][0].get<double>(), -0.3);
}

TEST_F(GridBaseTest, RefusesBadInputsBeforeRunning) {
  const io::Json smooth = smooth_result(ref.sha256);
  const io::JsonNode smooth_node(smooth, "smooth.json");
  // Another schema.
  io::Json other = smooth;
  other["schema"] = "sublens/grid";
  EXPECT_THROW(grid_base(io::JsonNode(other, "x.json"), nullptr, settings, ref), core::DataError);
  // Another dataset.
  EXPECT_THROW(grid_base(io::JsonNode(smooth_result(std::string(64, 'b')), "s.json"), nullptr, settings, ref),
               core::DataError);
  // Cells outside the 1" half-size image; a grid with no cells.
  SubhaloSearchSettings wide = settings;
  wide.grid.half_extent = 1.2;
  EXPECT_THROW(grid_base(smooth_node, nullptr, wide, ref), core::DataError);
  SubhaloSearchSettings empty = settings;
  empty.grid.cells_per_side = 0;
  EXPECT_THROW(grid_base(smooth_node, nullptr, empty, ref), core::DataError);
  // A refine of another dataset, a skipped refine, one without its search.
  const io::Json refine = refine_result(smooth, std::string(64, 'c'));
  const io::JsonNode foreign(refine, "r.json");
  EXPECT_THROW(grid_base(smooth_node, &foreign, settings, ref), core::DataError);
  io::Json skipped = io::make_document(kRefineSchema, 1);
  skipped["skipped"] = true;
  skipped["reason"] = "max Delta L 2 is not above 5";
  const io::JsonNode skipped_node(skipped, "r.json");
  try {
    grid_base(smooth_node, &skipped_node, settings, ref);
    FAIL() << "a skipped refine was accepted";
  } catch (const core::DataError& e) {
    EXPECT_NE(std::string(e.what()).find("skipped"), std::string::npos) << e.what();
  }
  io::Json bare = refine_result(smooth, ref.sha256);
  bare.erase("search");
  const io::JsonNode bare_node(bare, "r.json");
  EXPECT_THROW(grid_base(smooth_node, &bare_node, settings, ref), core::DataError);
}

}  // namespace
}  // namespace sublens::pipeline
