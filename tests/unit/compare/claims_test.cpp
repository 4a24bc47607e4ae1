#include "compare/claims.hpp"

#include <filesystem>

#include <gtest/gtest.h>

#include "io/atomic_output.hpp"
#include "io/json.hpp"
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

// 25 cells of dL `fill` with the given cells set: cells_with(1.0, {{2, 30.0}}).
std::vector<double> cells_with(double fill, std::initializer_list<std::pair<int, double>> set) {
  std::vector<double> cells(25, fill);
  for (const auto& [k, value] : set) cells[static_cast<std::size_t>(k)] = value;
  return cells;
}

// Writes a refine.json against a truth: its mass inside the 99% interval or not, the refined
// subhalo `distance` arcsec from the injected one.
void write_refine(const std::string& folder, bool mass_inside_99, double distance, double bias = 1.27) {
  io::Json refine = io::make_document("sublens/refine", 1);
  refine["posterior"] = {{"subhalo.log10_m200", {{"median", 9.8}, {"interval_68", {9.7, 9.9}}, {"interval_99", {9.5, 9.95}}}}};
  refine["truth"] = {{"subhalo", true}, {"distance", distance}, {"log10_m200_inside_99", mass_inside_99},
                     {"mass_bias_factor", bias}};
  io::write_json(folder + "/refine.json", refine);
}

TEST(Claims, RecoveryNeedsTheRefinedSubhaloAtTheInjectedOne) {
  testing::ScratchDir dir;
  const std::string root = dir.path().string();
  const auto paper = io::read_json(testing::shared_reference("../paper/paper-values.json"));
  std::vector<double> detection(25, 1.0);
  detection[2] = 37.3;
  for (const char* p : {"/p1", "/p2"}) write_grid(root + p + "/m5e9/decomposed-pixelised", detection);
  // C6: both detected with the mass inside 99%, but p1's refined subhalo sits 2.43" away (our
  // p1/m5e9 decomposed + pixelised): another subhalo, not the injected one recovered.
  write_refine(root + "/p1/m5e9/decomposed-pixelised", true, 2.43);
  write_refine(root + "/p2/m5e9/decomposed-pixelised", true, 0.1);
  ClaimVerdict c6 = evaluate_claims(root, io::JsonNode(paper)).claims[5];
  // The failing p1 case decides it although the p1 5e8 grid has not run.
  EXPECT_EQ(c6.status, "not reproduced") << c6.evidence;
  EXPECT_NE(c6.evidence.find("refined 2.43\" from the truth (cell 0.4\")"), std::string::npos) << c6.evidence;
  // Within a cell (0.4") of the truth it is the injected subhalo; the p1 5e8 grid is needed
  // too (the paper recovers it): not run without it, reproduced when it stays below 5...
  write_refine(root + "/p1/m5e9/decomposed-pixelised", true, 0.35);
  c6 = evaluate_claims(root, io::JsonNode(paper)).claims[5];
  EXPECT_EQ(c6.status, "not run") << c6.evidence;
  write_grid(root + "/p1/m5e8/decomposed-pixelised", std::vector<double>(25, 1.0));
  c6 = evaluate_claims(root, io::JsonNode(paper)).claims[5];
  EXPECT_EQ(c6.status, "reproduced") << c6.evidence;
  EXPECT_EQ(c6.evidence.find("from the truth"), std::string::npos) << c6.evidence;
  // ... and when it rises above 5, its refine must hold the truth inside 99%.
  std::vector<double> plausible(25, 1.0);
  plausible[2] = 9.3;
  write_grid(root + "/p1/m5e8/decomposed-pixelised", plausible);
  EXPECT_EQ(evaluate_claims(root, io::JsonNode(paper)).claims[5].status, "not run");
  write_refine(root + "/p1/m5e8/decomposed-pixelised", false, 0.2);
  EXPECT_EQ(evaluate_claims(root, io::JsonNode(paper)).claims[5].status, "not reproduced");
  write_refine(root + "/p1/m5e8/decomposed-pixelised", true, 0.2);
  EXPECT_EQ(evaluate_claims(root, io::JsonNode(paper)).claims[5].status, "reproduced");
  // C3 (mass overestimated by the paper's factor 5 and 4 within a factor of 2, truth outside
  // 99%) likewise needs the injected subhalo refined, and the smooth data's grid.
  for (const char* d : {"/m5e8", "/m5e9"}) {
    write_grid(root + "/p1" + d + "/ebpl-pixelised", detection);
    write_refine(root + "/p1" + d + "/ebpl-pixelised", false, 0.3, 4.5);
  }
  EXPECT_EQ(evaluate_claims(root, io::JsonNode(paper)).claims[2].status, "not run");
  write_grid(root + "/p1/smooth/ebpl-pixelised", std::vector<double>(25, 1.0));
  EXPECT_EQ(evaluate_claims(root, io::JsonNode(paper)).claims[2].status, "reproduced");
  // The smooth data's own signal in the same cell (a false positive where the subhalo is
  // injected, as on our projection 1) within 10 of the detection: not the subhalo's detection.
  write_grid(root + "/p1/smooth/ebpl-pixelised", cells_with(1.0, {{2, 30.0}}));
  const ClaimVerdict masked = evaluate_claims(root, io::JsonNode(paper)).claims[2];
  EXPECT_EQ(masked.status, "not reproduced") << masked.evidence;
  EXPECT_NE(masked.evidence.find("(smooth data there 30.0)"), std::string::npos) << masked.evidence;
  write_grid(root + "/p1/smooth/ebpl-pixelised", std::vector<double>(25, 1.0));
  // A 5e8 grid at or below 10 decides it without its refine.
  write_grid(root + "/p1/m5e8/ebpl-pixelised", cells_with(1.0, {{2, 4.0}}));
  std::filesystem::remove(root + "/p1/m5e8/ebpl-pixelised/refine.json");
  EXPECT_EQ(evaluate_claims(root, io::JsonNode(paper)).claims[2].status, "not reproduced");
  write_grid(root + "/p1/m5e8/ebpl-pixelised", detection);
  write_refine(root + "/p1/m5e8/ebpl-pixelised", false, 1.5, 4.5);
  EXPECT_EQ(evaluate_claims(root, io::JsonNode(paper)).claims[2].status, "not reproduced");
  // An overestimate well short of the paper's (1.85 against 4 for 5e9) is not its claim.
  write_refine(root + "/p1/m5e8/ebpl-pixelised", false, 0.3, 7.5);
  write_refine(root + "/p1/m5e9/ebpl-pixelised", false, 0.3, 1.85);
  const ClaimVerdict c3 = evaluate_claims(root, io::JsonNode(paper)).claims[2];
  EXPECT_EQ(c3.status, "not reproduced") << c3.evidence;
  EXPECT_NE(c3.evidence.find("bias 1.85 (paper 4)"), std::string::npos) << c3.evidence;
  // A refine that ended more than 10 below its grid's best cell (37.3) is not used: the claim
  // waits for it to be rerun (C4's 5e9 here, refined at dL 20.0).
  std::vector<double> detected(25, 1.0);
  detected[3] = 37.3;  // p2's injected subhalo at (0.32", -0.71"): cell (3, 0)
  write_grid(root + "/p2/m5e8/ebpl-pixelised", std::vector<double>(25, 1.0));
  write_grid(root + "/p2/m5e9/ebpl-pixelised", detected);
  write_refine(root + "/p2/m5e9/ebpl-pixelised", true, 0.1);
  EXPECT_EQ(evaluate_claims(root, io::JsonNode(paper)).claims[3].status, "reproduced");
  io::Json refine = io::read_json(root + "/p2/m5e9/ebpl-pixelised/refine.json").root;
  refine["delta_log_likelihood"] = 20.0;
  io::write_json(root + "/p2/m5e9/ebpl-pixelised/refine.json", refine);
  const ClaimsReport unconverged = evaluate_claims(root, io::JsonNode(paper));
  EXPECT_EQ(unconverged.claims[3].status, "not run") << unconverged.claims[3].evidence;
  EXPECT_NE(unconverged.claims[3].evidence.find("refine not converged (its dL 20.0 against the grid's 37.3"),
            std::string::npos) << unconverged.claims[3].evidence;
  EXPECT_NE(unconverged.markdown().find("refine not converged (dL 20.0)"), std::string::npos);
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
  // The paper's cell and mass beside ours (issue 9 item 3): the grid's estimate on this row,
  // the refine's 68% and 99% errors on others.
  EXPECT_NE(report.markdown().find("| 21.4 | (0, 2) | false positive | 9.80 +0.40 -0.50 (grid) | 21.4 | (0, 2) |"),
            std::string::npos) << report.markdown();
  EXPECT_NE(report.markdown().find("| 81.4 | (4, 3) | detection | 10.30 +0.20 -0.20 | not run |"), std::string::npos);
  EXPECT_NE(report.markdown().find("| plausible | 10.10 +0.50 -1.20 (99%) |"), std::string::npos);
  // In LaTeX a "%" of the text would start a comment.
  const std::string latex = report.latex();
  EXPECT_NE(latex.find("(99\\%)"), std::string::npos);
  EXPECT_EQ(latex.find("99% "), std::string::npos) << latex;
  // C5 ("no false positive for either projection, with either source"): not run while every
  // case is missing or clean, decided by one false positive however many cases have run.
  EXPECT_EQ(evaluate_claims(root, io::JsonNode(paper)).claims[4].status, "not run");
  write_grid(root + "/p1/smooth/decomposed-parametric", flat);
  EXPECT_EQ(evaluate_claims(root, io::JsonNode(paper)).claims[4].status, "not run");
  write_grid(root + "/p1/smooth/decomposed-pixelised", false_positive);
  EXPECT_EQ(evaluate_claims(root, io::JsonNode(paper)).claims[4].status, "not reproduced");
}

TEST(Claims, ADetectionAwayFromTheInjectedSubhaloIsAFalsePositive) {
  // The paper calls its eBPL parametric p1 5e8 detection ("middle left", far from the truth
  // at (0.81", 0.12"), cell (4, 2)) a false positive.
  testing::ScratchDir dir;
  const std::string root = dir.path().string();
  const auto paper = io::read_json(testing::shared_reference("../paper/paper-values.json"));
  auto row_of = [&](const ClaimsReport& report, const std::string& model, const std::string& source, int projection,
                    const std::string& dataset) {
    for (const auto& row : report.rows)
      if (row["model"] == model && row["source"] == source && row["projection"] == projection &&
          row["dataset"] == dataset)
        return row["ours"];
    ADD_FAILURE() << "no row " << model << " " << source << " p" << projection << " " << dataset;
    return io::Json();
  };
  const std::string folder = root + "/p1/m5e8/ebpl-parametric";
  std::vector<double> far(25, 1.0), near(25, 1.0), weak(25, 1.0);
  far[10] = 250;   // column 0, row 2: middle left
  near[19] = 250;  // column 4, row 3: beside the truth's cell
  weak[10] = 8;    // plausible only, far: "plausible, elsewhere", not the paper's plausible
  write_grid(folder, far);
  EXPECT_EQ(row_of(evaluate_claims(root, io::JsonNode(paper)), "ebpl", "parametric", 1, "m5e8")["verdict"],
            "false positive");
  // The injected position is the dataset's truth.json's (a user's DATASETS_FILE), not the
  // paper's: with the subhalo put middle left, the same cell is its detection.
  io::write_json(root + "/p1/m5e8/truth.json",
                        io::Json{{"schema", "sublens/simulation-truth"}, {"version", 1},
                                 {"model", {{"mass", io::Json::array({io::Json{{"type", "nfw_m200"},
                                                                             {"name", "subhalo"},
                                                                             {"centre", {-0.81, 0.12}},
                                                                             {"m200", 5e8}}})}}}});
  EXPECT_EQ(row_of(evaluate_claims(root, io::JsonNode(paper)), "ebpl", "parametric", 1, "m5e8")["verdict"],
            "detection");
  std::filesystem::remove(root + "/p1/m5e8/truth.json");
  write_grid(folder, near);
  EXPECT_EQ(row_of(evaluate_claims(root, io::JsonNode(paper)), "ebpl", "parametric", 1, "m5e8")["verdict"],
            "detection");
  write_grid(folder, weak);
  EXPECT_EQ(row_of(evaluate_claims(root, io::JsonNode(paper)), "ebpl", "parametric", 1, "m5e8")["verdict"],
            "plausible, elsewhere");
  write_grid(folder, cells_with(1.0, {{19, 8.0}}));
  EXPECT_EQ(row_of(evaluate_claims(root, io::JsonNode(paper)), "ebpl", "parametric", 1, "m5e8")["verdict"],
            "plausible");
  // On smooth data a plausible signal keeps its name (the paper's verdicts there are
  // "none" or "false positive", so it is not the paper's either way).
  write_grid(root + "/p1/smooth/ebpl-parametric", weak);
  EXPECT_EQ(row_of(evaluate_claims(root, io::JsonNode(paper)), "ebpl", "parametric", 1, "smooth")["verdict"],
            "plausible");
  // A refine decides it over the grid's cell: near in the grid, refined 2" away.
  write_grid(folder, near);
  write_refine(folder, false, 2.0);
  EXPECT_EQ(row_of(evaluate_claims(root, io::JsonNode(paper)), "ebpl", "parametric", 1, "m5e8")["verdict"],
            "false positive");
  write_refine(folder, true, 0.2);
  const io::Json refined = row_of(evaluate_claims(root, io::JsonNode(paper)), "ebpl", "parametric", 1, "m5e8");
  EXPECT_EQ(refined["verdict"], "detection");
  // Both mass intervals are [median, +, -], as the paper's "refine_log10_m200" and
  // "refine_log10_m200_99" (write_refine: median 9.8, 68% [9.7, 9.9], 99% [9.5, 9.95]).
  ASSERT_EQ(refined["refine_log10_m200_99"].size(), 3u);
  EXPECT_DOUBLE_EQ(refined["refine_log10_m200_99"][0].get<double>(), 9.8);
  EXPECT_NEAR(refined["refine_log10_m200_99"][1].get<double>(), 0.15, 1e-12);
  EXPECT_NEAR(refined["refine_log10_m200_99"][2].get<double>(), 0.3, 1e-12);
  EXPECT_NEAR(refined["refine_log10_m200"][1].get<double>(), 0.1, 1e-12);
  // Projection 2's truth (0.32", -0.71") is in cell (3, 0): the paper's decomposed p2 5e9 cell
  // (2, 0) is beside it.
  std::vector<double> p2(25, 1.0);
  p2[2] = 15.8;
  write_grid(root + "/p2/m5e9/decomposed-pixelised", p2);
  EXPECT_EQ(row_of(evaluate_claims(root, io::JsonNode(paper)), "decomposed", "pixelised", 2, "m5e9")["verdict"],
            "detection");
}

TEST(Claims, AMissingResultsFolderIsAnError) {
  const auto paper = io::read_json(testing::shared_reference("../paper/paper-values.json"));
  EXPECT_THROW(evaluate_claims("/nonexistent/results", io::JsonNode(paper)), core::InputError);
}

TEST(Claims, APixelisedGridCarriesItsMeshNoise) {
  testing::ScratchDir dir;
  const std::string root = dir.path().string();
  std::vector<double> plausible(25, 1.0);
  plausible[3] = 8.1;  // our p2/smooth eBPL + pixelised
  const std::string folder = root + "/p2/smooth/ebpl-pixelised";
  write_grid(folder, plausible);
  const auto paper = io::read_json(testing::shared_reference("../paper/paper-values.json"));
  const auto c2_of = [&] { return evaluate_claims(root, io::JsonNode(paper)).claims[1]; };
  EXPECT_EQ(c2_of().evidence.find("other meshes"), std::string::npos) << "no mesh_noise.json yet";
  io::Json noise = io::make_document("sublens/mesh-noise", 1);
  noise["max"] = {{"grid_max_other_meshes",
                   {{"meshes", 50}, {"rejected", 0}, {"mean", 3.26}, {"sd", 1.5}, {"fraction_above_5", 0.12}}}};
  io::write_json(folder + "/mesh_noise.json", noise);
  const ClaimsReport report = evaluate_claims(root, io::JsonNode(paper));
  // 8.1 > 5 on its own mesh, but the other meshes' maxima (3.26 +- 2 x 1.5) straddle 5: the
  // mesh, not the lens model, decides it.
  EXPECT_EQ(report.claims[1].status, "undecided (mesh noise)") << report.claims[1].evidence;
  EXPECT_NE(report.claims[1].evidence.find("undecided: the maxima on other meshes"), std::string::npos);
  EXPECT_NE(report.claims[1].evidence.find("max dL 8.1 (on 50 other meshes 3.3 +- 1.5, above 5 on 12%)"),
            std::string::npos)
      << report.claims[1].evidence;
  const io::Json* row = nullptr;
  for (const auto& r : report.rows)
    if (r["projection"] == 2 && r["dataset"] == "smooth" && r["model"] == "ebpl" && r["source"] == "pixelised") row = &r;
  ASSERT_NE(row, nullptr);
  EXPECT_DOUBLE_EQ((*row)["ours"]["max_dL_other_meshes"]["sd"].get<double>(), 1.5);
  EXPECT_NE(report.markdown().find("| 8.1 (other meshes 3.3 +- 1.5) |"), std::string::npos) << report.markdown();
  // Every mesh above 5 too (12.0 +- 2 x 1.5): decided, the grid's own verdict.
  noise["max"]["grid_max_other_meshes"]["mean"] = 12.0;
  io::write_json(folder + "/mesh_noise.json", noise);
  EXPECT_EQ(c2_of().status, "not reproduced");
  // Every other mesh at or below 5 while this one reads 8.1: undecided as well.
  noise["max"]["grid_max_other_meshes"]["mean"] = 1.0;
  noise["max"]["grid_max_other_meshes"]["sd"] = 0.5;
  io::write_json(folder + "/mesh_noise.json", noise);
  EXPECT_EQ(c2_of().status, "undecided (mesh noise)");
  // C5: a parametric false positive decides it whatever the pixelised grids' noise.
  for (int p : {1, 2}) write_grid(root + "/p" + std::to_string(p) + "/smooth/decomposed-parametric", std::vector<double>(25, 1.0));
  const std::string pix1 = root + "/p1/smooth/decomposed-pixelised";
  write_grid(pix1, plausible);
  write_grid(root + "/p2/smooth/decomposed-pixelised", std::vector<double>(25, 1.0));
  io::write_json(pix1 + "/mesh_noise.json", noise);
  EXPECT_EQ(evaluate_claims(root, io::JsonNode(paper)).claims[4].status, "undecided (mesh noise)");
  write_grid(root + "/p1/smooth/decomposed-parametric", cells_with(1.0, {{7, 22.7}}));
  EXPECT_EQ(evaluate_claims(root, io::JsonNode(paper)).claims[4].status, "not reproduced");
  // Another schema is refused, not read as mesh noise.
  noise["schema"] = "sublens/grid";
  io::write_json(folder + "/mesh_noise.json", noise);
  EXPECT_THROW(evaluate_claims(root, io::JsonNode(paper)), core::Error);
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
  // The paper's ratio is projection 1's eBPL fits ("~250 compared to ~25"): two pairs there,
  // ratios 20 and 4, give the median 12 (their mean, not the larger one); the p2 pair (the
  // false positive's) does not count.
  write_grid(root + "/p1/smooth/ebpl-pixelised", grid_with_max(10.0));
  write_grid(root + "/p1/smooth/ebpl-parametric", grid_with_max(200.0));
  write_grid(root + "/p1/m5e8/ebpl-pixelised", grid_with_max(8.0));
  write_grid(root + "/p1/m5e8/ebpl-parametric", grid_with_max(32.0));
  write_grid(root + "/p2/smooth/ebpl-pixelised", grid_with_max(30.0));
  write_grid(root + "/p2/smooth/ebpl-parametric", grid_with_max(32.0));
  ClaimsReport report = evaluate_claims(root, io::JsonNode(paper));
  EXPECT_NE(report.claims[6].evidence.find("ratio 12.0 over 2 datasets"), std::string::npos) << report.claims[6].evidence;
  EXPECT_EQ(report.claims[6].status, "reproduced") << report.claims[6].evidence;
  // A third pair of ratio 2 makes the median 4: short of an order of magnitude (needs 5).
  write_grid(root + "/p1/m5e9/ebpl-pixelised", grid_with_max(50.0));
  write_grid(root + "/p1/m5e9/ebpl-parametric", grid_with_max(100.0));
  report = evaluate_claims(root, io::JsonNode(paper));
  EXPECT_NE(report.claims[6].evidence.find("ratio 4.0 over 3 datasets"), std::string::npos) << report.claims[6].evidence;
  EXPECT_EQ(report.claims[6].status, "not reproduced") << report.claims[6].evidence;
}

TEST(Claims, ThePapersOwnNumbersReproduceEveryClaim) {
  // A results tree made from paper-values.json's "results": each grid's maximum the paper's
  // max dL (4 for "below 5", 1.5 for "below 2.5"), in the paper's cell or, with a subhalo, in
  // the injected one's; the paper's offset signals (the decomposed 5e9 fits) as a far cell at
  // 12.5; a refine wherever the paper gives a refined mass, with its "truth inside 99%" and mass
  // bias and the refined subhalo at the injected one. Every claim rule must pass on it: a rule
  // the paper itself would fail is the wrong rule.
  testing::ScratchDir dir;
  const std::string root = dir.path().string();
  const auto paper = io::read_json(testing::shared_reference("../paper/paper-values.json"));
  const io::Json& results = paper.root["results"];
  for (const auto& entry : results) {
    const std::string dataset = dataset_name(entry["subhalo"]);
    const int projection = entry["projection"].get<int>();
    const std::string folder = root + "/p" + std::to_string(projection) + "/" + dataset + "/" +
                               entry["model"].get<std::string>() + "-" + entry["source"].get<std::string>();
    double max = 0;
    if (entry.contains("max_dL")) {
      max = entry["max_dL"].get<double>();
    } else if (entry.contains("max_dL_below")) {
      max = entry["max_dL_below"].get<double>() - 1.0;
    } else {
      continue;  // a verdict without a number (decomposed parametric p2 5e8)
    }
    std::vector<double> cells(25, 0.5);
    // The injected subhalo's cell: (4, 2) on p1 at (0.81", 0.12"), (3, 0) on p2 at (0.32", -0.71").
    int at = entry.contains("cell") ? entry["cell"][1].get<int>() * 5 + entry["cell"][0].get<int>() : 12;
    if (dataset != "smooth") at = projection == 1 ? 14 : 3;
    cells[at] = max;
    if (entry.contains("offset_signals_dL")) cells[20] = 12.5;
    write_grid(folder, cells);
    if (entry.contains("truth_in_99")) {
      write_refine(folder, entry["truth_in_99"].get<bool>(), 0.1, entry.value("mass_bias_factor", 1.0));
    }
  }
  const ClaimsReport report = evaluate_claims(root, io::JsonNode(paper));
  ASSERT_EQ(report.claims.size(), 8u);
  for (const auto& claim : report.claims) EXPECT_EQ(claim.status, "reproduced") << claim.id << ": " << claim.evidence;
  // C8 wants the truth's cells above the offset ones: an offset cell that wins is an offset
  // detection, not the paper's mimicking signal.
  std::vector<double> offset_wins(25, 0.5);
  offset_wins[14] = 36.0;
  offset_wins[20] = 40.0;
  write_grid(root + "/p1/m5e9/decomposed-pixelised", offset_wins);
  const ClaimVerdict c8 = evaluate_claims(root, io::JsonNode(paper)).claims[7];
  EXPECT_EQ(c8.status, "not reproduced") << c8.evidence;
  EXPECT_NE(c8.evidence.find("p1: the truth's cells 36.0, largest away from them 40.0"), std::string::npos) << c8.evidence;
  // ... and the offset cell must rise over its own smooth-data value: 12.5 there on the smooth
  // data too is the model's (or mesh's) own signal, not the subhalo's doing.
  write_grid(root + "/p1/m5e9/decomposed-pixelised", cells_with(0.5, {{14, 36.0}, {20, 12.5}}));
  EXPECT_EQ(evaluate_claims(root, io::JsonNode(paper)).claims[7].status, "reproduced");
  write_grid(root + "/p1/smooth/decomposed-pixelised", cells_with(0.5, {{20, 10.0}}));
  const ClaimVerdict own = evaluate_claims(root, io::JsonNode(paper)).claims[7];
  EXPECT_EQ(own.status, "not reproduced") << own.evidence;
  EXPECT_NE(own.evidence.find("largest rise away from them over the smooth data's grid 2.5"), std::string::npos)
      << own.evidence;
}

TEST(Claims, ARefineOfAnEarlierGridIsNotTheGridsRefine) {
  testing::ScratchDir dir;
  const std::string root = dir.path().string();
  const auto paper = io::read_json(testing::shared_reference("../paper/paper-values.json"));
  const std::string folder = root + "/p1/m5e9/ebpl-pixelised";
  std::vector<double> cells(25, 1.0);
  cells[14] = 144.3;
  write_grid(folder, cells);
  write_refine(folder, false, 0.03);
  // The refine records the grid file it read, as bin/refine's provenance does.
  auto record_grid = [&](const std::string& sha256) {
    io::Json refine = io::read_json(folder + "/refine.json").root;
    refine["grid"] = folder + "/grid.json";
    refine["provenance"] = {{"inputs", {{{"path", folder + "/truth.json"}, {"sha256", "00"}},
                                        {{"path", folder + "/grid.json"}, {"sha256", sha256}}}}};
    io::write_json(folder + "/refine.json", refine);
  };
  record_grid(io::sha256_of_file(folder + "/grid.json"));
  OurResult ours = read_our_result(root, 1, "m5e9", "ebpl", "pixelised");
  EXPECT_TRUE(ours.refined);
  EXPECT_FALSE(ours.refine_stale);
  // The grid collected again (one cell rose): the refine belongs to the old file.
  cells[3] = 2.5;
  write_grid(folder, cells);
  ours = read_our_result(root, 1, "m5e9", "ebpl", "pixelised");
  EXPECT_FALSE(ours.refined);
  EXPECT_TRUE(ours.refine_stale);
  EXPECT_FALSE(ours.truth_in_99.has_value());
  const ClaimsReport report = evaluate_claims(root, io::JsonNode(paper));
  const std::string table = report.markdown();
  EXPECT_NE(table.find("| 144.3 | (4, 2) | detection | refine of an earlier grid |"), std::string::npos) << table;
  // Recorded against the new file, it is the grid's refine again.
  record_grid(io::sha256_of_file(folder + "/grid.json"));
  EXPECT_TRUE(read_our_result(root, 1, "m5e9", "ebpl", "pixelised").refined);
}

}  // namespace
}  // namespace sublens::compare
