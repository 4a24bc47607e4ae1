#include "compare/claims.hpp"

#include <filesystem>

#include <gtest/gtest.h>

#include "support/test_support.hpp"

namespace sublens::compare {
namespace {

// Writes a grid.json whose cell k has dL = values[k] (5 x 5).
void write_grid(const std::string& folder, const std::vector<double>& values) {
  std::filesystem::create_directories(folder);
  io::Json grid = io::make_document("sublens/grid", 1);
  grid["grid"] = {{"cells_per_side", 5}, {"half_extent", 1.0}};
  io::Json cells = io::Json::array();
  int best = 0;
  for (int k = 0; k < 25; ++k) {
    cells.push_back({{"index", k}, {"delta_log_likelihood", values[k]}});
    if (values[k] > values[best]) best = k;
  }
  grid["cells"] = cells;
  grid["max"] = {{"delta_log_likelihood", values[best]}, {"column", best % 5}, {"row", best / 5},
                 {"verdict", values[best] > 10 ? "detection" : values[best] > 5 ? "plausible" : "none"}};
  io::write_json(folder + "/grid.json", grid);
}

TEST(Claims, DecisionsFollowTheStatedRules) {
  testing::ScratchDir dir;
  const std::string root = dir.path().string();
  std::vector<double> flat(25, 1.0);
  std::vector<double> false_positive = flat;
  false_positive[10] = 21.4;  // column 0, row 2: the paper's projection-1 false positive
  write_grid(root + "/p1/smooth/ebpl-pixelised", false_positive);
  write_grid(root + "/p2/smooth/ebpl-pixelised", flat);
  const auto paper = io::read_json(testing::shared_reference("../paper/paper-values.json"));
  const ClaimsReport report = evaluate_claims(root, io::JsonNode(paper));
  ASSERT_EQ(report.claims.size(), 8u);
  EXPECT_EQ(report.claims[0].status, "reproduced") << report.claims[0].evidence;
  EXPECT_EQ(report.claims[1].status, "reproduced") << report.claims[1].evidence;
  EXPECT_EQ(report.claims[2].status, "not run");
  EXPECT_EQ(report.rows.size(), paper.root["results"].size());
  EXPECT_TRUE(report.rows[0]["ours"]["present"].get<bool>());
  EXPECT_EQ(report.rows[0]["ours"]["cell"][0].get<int>(), 0);
  EXPECT_EQ(report.rows[0]["ours"]["cell"][1].get<int>(), 2);
  // A detection on data with no subhalo is called what the paper calls it.
  EXPECT_EQ(report.rows[0]["ours"]["verdict"], "false positive");
  EXPECT_EQ(report.rows[1]["ours"]["verdict"], "none");
  // A round projection that does show a detection contradicts C2.
  write_grid(root + "/p2/smooth/ebpl-pixelised", false_positive);
  EXPECT_EQ(evaluate_claims(root, io::JsonNode(paper)).claims[1].status, "not reproduced");
  EXPECT_NE(report.markdown().find("| ebpl | pixelised | 1 | smooth | 21.4 |"), std::string::npos);
  // C5 ("no false positive for either projection, with either source"): not run while every
  // case is missing or clean, decided by one false positive however many cases have run.
  EXPECT_EQ(evaluate_claims(root, io::JsonNode(paper)).claims[4].status, "not run");
  write_grid(root + "/p1/smooth/decomposed-parametric", flat);
  EXPECT_EQ(evaluate_claims(root, io::JsonNode(paper)).claims[4].status, "not run");
  write_grid(root + "/p1/smooth/decomposed-pixelised", false_positive);
  EXPECT_EQ(evaluate_claims(root, io::JsonNode(paper)).claims[4].status, "not reproduced");
}

TEST(Claims, ParametricToPixelisedRatioIsTheMedianOverPairs) {
  testing::ScratchDir dir;
  const std::string root = dir.path().string();
  const auto paper = io::read_json(testing::shared_reference("../paper/paper-values.json"));
  auto grid_with_max = [](double value) {
    std::vector<double> cells(25, 0.0);
    cells[12] = value;
    return cells;
  };
  // Two pairs, ratios 20 (p1) and 4 (p2): the median is their mean, 12, not the larger one.
  write_grid(root + "/p1/smooth/ebpl-pixelised", grid_with_max(10.0));
  write_grid(root + "/p1/smooth/ebpl-parametric", grid_with_max(200.0));
  write_grid(root + "/p2/smooth/ebpl-pixelised", grid_with_max(8.0));
  write_grid(root + "/p2/smooth/ebpl-parametric", grid_with_max(32.0));
  ClaimsReport report = evaluate_claims(root, io::JsonNode(paper));
  EXPECT_NE(report.claims[6].evidence.find("ratio 12.0 over 2 pairs"), std::string::npos) << report.claims[6].evidence;
  EXPECT_EQ(report.claims[6].status, "reproduced") << report.claims[6].evidence;
  // A third pair of ratio 2 makes the median 4: not an order of magnitude.
  write_grid(root + "/p1/m5e9/ebpl-pixelised", grid_with_max(50.0));
  write_grid(root + "/p1/m5e9/ebpl-parametric", grid_with_max(100.0));
  report = evaluate_claims(root, io::JsonNode(paper));
  EXPECT_NE(report.claims[6].evidence.find("ratio 4.0 over 3 pairs"), std::string::npos) << report.claims[6].evidence;
  EXPECT_EQ(report.claims[6].status, "not reproduced") << report.claims[6].evidence;
}

}  // namespace
}  // namespace sublens::compare
