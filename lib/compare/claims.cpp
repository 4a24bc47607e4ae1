#include "compare/claims.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <tuple>

#include "core/error.hpp"
#include "imaging/simulation.hpp"
#include "io/atomic_output.hpp"

namespace sublens::compare {

namespace fs = std::filesystem;

namespace {

std::string fmt(double value, int digits = 1) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(digits);
  out << value;
  return out.str();
}

// A grid cell as the paper writes it: "(column, row)".
std::string cell_label(int column, int row) {
  return "(" + std::to_string(column) + ", " + std::to_string(row) + ")";
}

// The paper's subhalo positions (its §2.3; experiments/datasets.json), for results whose
// dataset has no truth.json.
std::pair<double, double> paper_subhalo_position(int projection) {
  return projection == 1 ? std::pair{0.81, 0.12} : std::pair{0.32, -0.71};
}

// The cell (column, row) holding a result's injected subhalo on its grid of cells_per_side
// cells over +-half_extent (5 x 5 over +-1" in the paper).
std::pair<int, int> truth_cell(const OurResult& r) {
  const double half_extent = r.cell_size * r.cells_per_side / 2;
  return {std::clamp(static_cast<int>(std::floor((r.truth_x + half_extent) / r.cell_size)), 0, r.cells_per_side - 1),
          std::clamp(static_cast<int>(std::floor((r.truth_y + half_extent) / r.cell_size)), 0, r.cells_per_side - 1)};
}

// Whether a result's subhalo is the injected one. Refined, its position is known: within a
// cell size of the truth (found_injected, as C3, C4 and C6 test it). Unrefined, only the
// grid's best cell is: the truth's cell or a neighbour (as C8 reads the grid), since a cell
// beside the truth's holds the subhalo's signal too (the paper's p1 detections are in (4, 3),
// the truth in (4, 2)). A neighbour's centre can lie up to ~1.5 cells from the truth, so the
// unrefined test is the looser one: a refine can turn a grid "detection" into a false positive.
// Whether a pixelised grid's maximum is decided against a threshold despite its mesh: its own
// value and the maxima on other KMeans meshes (mesh_noise.json: mean +- 2 sd) all on the same
// side (the maximum on smooth data moves by ~9 nats from mesh to mesh, README). Without a
// measured mesh noise it is decided by its own value.
bool mesh_decides(const OurResult& r, double threshold) {
  if (!r.present || r.meshes <= 0) return true;
  const double lo = r.mesh_mean - 2 * r.mesh_sd, hi = r.mesh_mean + 2 * r.mesh_sd;
  return r.max_delta_logl > threshold ? lo > threshold : hi <= threshold;
}

bool near_injected(const OurResult& r) {
  if (r.truth_distance) return r.found_injected();
  if (r.cells_per_side <= 0) return true;
  const auto [tc, tr] = truth_cell(r);
  return std::abs(r.column - tc) <= 1 && std::abs(r.row - tr) <= 1;
}

}  // namespace

std::string dataset_name(const io::Json& subhalo_m200) {
  if (subhalo_m200.is_null()) return "smooth";
  const double m = subhalo_m200.get<double>();
  if (std::abs(m - 5e8) < 1) return "m5e8";
  if (std::abs(m - 5e9) < 1) return "m5e9";
  return "m" + fmt(m, 0);
}

OurResult read_our_result(const std::string& results_dir, int projection, const std::string& dataset,
                          const std::string& model, const std::string& source) {
  OurResult ours;
  const fs::path folder = fs::path(results_dir) / ("p" + std::to_string(projection)) / dataset /
                          (model + "-" + source);
  const fs::path grid_path = folder / "grid.json";
  if (!fs::exists(grid_path)) return ours;
  const auto grid_document = io::read_json(grid_path.string());
  io::require_schema(grid_document, "sublens/grid", 1);
  const io::JsonNode grid(grid_document);
  ours.present = true;
  const io::JsonNode best = grid.at("max");
  ours.max_delta_logl = best.at("delta_log_likelihood").number();
  ours.column = static_cast<int>(best.at("column").integer());
  ours.row = static_cast<int>(best.at("row").integer());
  ours.verdict = best.at("verdict").string();
  ours.cells_per_side = static_cast<int>(grid.at("grid").at("cells_per_side").integer());
  ours.cell_size = 2.0 * grid.at("grid").at("half_extent").number() / ours.cells_per_side;
  std::tie(ours.truth_x, ours.truth_y) = paper_subhalo_position(projection);
  const fs::path truth_path = folder.parent_path() / "truth.json";
  if (fs::exists(truth_path)) {
    const auto truth_document = io::read_json(truth_path.string());
    io::require_schema(truth_document, imaging::kSimulationTruthSchema, 1);
    // The dataset's own subhalo (simulate names it "subhalo"), not a second one a user added.
    const auto injected = imaging::injected_subhaloes(io::JsonNode(truth_document));
    const auto own = std::find_if(injected.begin(), injected.end(), [](const auto& s) { return s.name == "subhalo"; });
    if (own != injected.end()) ours.truth_x = own->centre_x, ours.truth_y = own->centre_y;
    else if (!injected.empty()) ours.truth_x = injected.front().centre_x, ours.truth_y = injected.front().centre_y;
  }
  const io::JsonNode cells = grid.at("cells");
  for (std::size_t i = 0; i < cells.size(); ++i) {
    ours.cell_delta_logl.push_back(cells.at(i).at("delta_log_likelihood").number());
  }
  const fs::path noise_path = folder / "mesh_noise.json";
  if (fs::exists(noise_path)) {
    const auto noise_document = io::read_json(noise_path.string());
    io::require_schema(noise_document, "sublens/mesh-noise", 1);
    const io::JsonNode other = io::JsonNode(noise_document).at("max").at("grid_max_other_meshes");
    ours.meshes = static_cast<int>(other.at("meshes").integer());
    if (ours.meshes > 0) {
      ours.mesh_mean = other.at("mean").number();
      ours.mesh_sd = other.at("sd").number();
      ours.mesh_fraction_above_5 = other.at("fraction_above_5").number();
    }
  }
  const fs::path refine_path = folder / "refine.json";
  if (fs::exists(refine_path)) {
    const auto refine_document = io::read_json(refine_path.string());
    io::require_schema(refine_document, "sublens/refine", 1);
    const io::JsonNode refine(refine_document);
    // A refine made from another version of this grid (collected again since, e.g. with a second
    // start per cell) no longer belongs to it, skipped or not: make reruns it, and until then its
    // numbers are not this grid's.
    if (refine.has("grid") && refine.has("provenance") && refine.at("provenance").has("inputs")) {
      const std::string given = refine.at("grid").string();
      const io::JsonNode inputs = refine.at("provenance").at("inputs");
      for (std::size_t i = 0; i < inputs.size(); ++i) {
        if (inputs.at(i).at("path").string() != given) continue;
        if (inputs.at(i).at("sha256").string() != io::sha256_of_file(grid_path.string())) {
          ours.refine_stale = true;
          return ours;
        }
      }
    }
    if (refine.has("skipped") && refine.at("skipped").boolean()) return ours;
    if (refine.has("delta_log_likelihood")) {
      ours.refine_delta_logl = refine.at("delta_log_likelihood").number();
      if (ours.refine_delta_logl < ours.max_delta_logl - 10) {
        ours.refine_unconverged = true;
        return ours;
      }
    }
    const io::JsonNode mass = refine.at("posterior").at("subhalo.log10_m200");
    ours.refined = true;
    ours.log10_m200_median = mass.at("median").number();
    const auto i68 = mass.at("interval_68").numbers();
    const auto i99 = mass.at("interval_99").numbers();
    ours.log10_m200_lo68 = i68.at(0);
    ours.log10_m200_hi68 = i68.at(1);
    ours.log10_m200_lo99 = i99.at(0);
    ours.log10_m200_hi99 = i99.at(1);
    if (refine.has("truth")) {
      const io::JsonNode truth = refine.at("truth");
      if (truth.has("log10_m200_inside_99")) ours.truth_in_99 = truth.at("log10_m200_inside_99").boolean();
      if (truth.has("mass_bias_factor")) ours.mass_bias_factor = truth.at("mass_bias_factor").number();
      if (truth.has("distance")) ours.truth_distance = truth.at("distance").number();
    }
  }
  return ours;
}

ClaimsReport evaluate_claims(const std::string& results_dir, const io::JsonNode& paper) {
  if (!fs::is_directory(results_dir)) {
    throw core::InputError(core::Location{results_dir, ""}, "no such results folder", {},
                           "the folder holding p1/, p2/ (a reproduction's RESULTS)");
  }
  ClaimsReport report;
  const io::JsonNode results = paper.at("results");
  auto ours_for = [&](const std::string& model, const std::string& source, int projection,
                      const std::string& dataset) {
    return read_our_result(results_dir, projection, dataset, model, source);
  };
  // The paper's entry for one result (paper-values.json "results"), when it lists one.
  auto paper_entry = [&](const std::string& model, const std::string& source, int projection,
                         const std::string& dataset) -> std::optional<io::JsonNode> {
    for (std::size_t i = 0; i < results.size(); ++i) {
      const io::JsonNode entry = results.at(i);
      if (entry.at("model").string() == model && entry.at("source").string() == source &&
          entry.at("projection").integer() == projection && dataset_name(entry.at("subhalo").raw()) == dataset)
        return entry;
    }
    return std::nullopt;
  };
  auto paper_number = [&](const std::string& model, const std::string& source, int projection,
                          const std::string& dataset, const std::string& key) -> std::optional<double> {
    const auto entry = paper_entry(model, source, projection, dataset);
    if (!entry || !entry->has(key)) return std::nullopt;
    return entry->at(key).number();
  };
  auto paper_cell_of = [&](const std::string& model, const std::string& source, int projection,
                           const std::string& dataset) -> std::string {
    const auto entry = paper_entry(model, source, projection, dataset);
    if (!entry || !entry->has("cell")) return "not given";
    const auto cell = entry->at("cell").numbers();
    return cell_label(static_cast<int>(cell.at(0)), static_cast<int>(cell.at(1)));
  };
  auto cell_text = [](const OurResult& r) { return cell_label(r.column, r.row); };
  for (std::size_t i = 0; i < results.size(); ++i) {
    const io::JsonNode entry = results.at(i);
    const std::string model = entry.at("model").string(), source = entry.at("source").string();
    const int projection = static_cast<int>(entry.at("projection").integer());
    const std::string dataset = dataset_name(entry.at("subhalo").raw());
    const OurResult ours = ours_for(model, source, projection, dataset);
    io::Json row = io::Json::object();
    row["model"] = model;
    row["source"] = source;
    row["projection"] = projection;
    row["dataset"] = dataset;
    row["paper"] = entry.raw();
    io::Json our = io::Json::object();
    our["present"] = ours.present;
    if (ours.present) {
      our["max_dL"] = ours.max_delta_logl;
      our["cell"] = {ours.column, ours.row};
      // On data with no subhalo a detection is a false positive (the paper's word for it); so
      // is one on subhalo data found away from the injected subhalo (the paper's eBPL
      // parametric p1 5e8, "middle left", §4.1): judged by the refined subhalo when there is
      // one (within a cell of the truth), else by the grid's best cell (the truth's cell or a
      // neighbour, as C8 reads the grid).
      our["verdict"] = ours.verdict;
      if (ours.verdict == "detection" && (dataset == "smooth" || !near_injected(ours)))
        our["verdict"] = "false positive";
      // A plausible signal on subhalo data away from the injected subhalo is not the paper's
      // "plausible" (its are at the truth): said so, and not counted as the paper's verdict.
      if (ours.verdict == "plausible" && dataset != "smooth" && !near_injected(ours))
        our["verdict"] = "plausible, elsewhere";
      if (ours.refine_stale) our["refine_stale"] = true;
      if (ours.refine_unconverged) our["refine_unconverged"] = ours.refine_delta_logl;
      if (ours.meshes > 0) {
        our["max_dL_other_meshes"] = {{"meshes", ours.meshes}, {"mean", ours.mesh_mean}, {"sd", ours.mesh_sd},
                                      {"fraction_above_5", ours.mesh_fraction_above_5}};
      }
      if (ours.refined) {
        our["refine_log10_m200"] = {ours.log10_m200_median, ours.log10_m200_hi68 - ours.log10_m200_median,
                                    ours.log10_m200_median - ours.log10_m200_lo68};
        // [median, +, -] as the paper's "refine_log10_m200_99" (its 99% errors), beside the
        // 68% ones above.
        our["refine_log10_m200_99"] = {ours.log10_m200_median, ours.log10_m200_hi99 - ours.log10_m200_median,
                                       ours.log10_m200_median - ours.log10_m200_lo99};
        if (ours.truth_in_99) our["truth_in_99"] = *ours.truth_in_99;
        if (ours.mass_bias_factor) our["mass_bias_factor"] = *ours.mass_bias_factor;
        if (ours.truth_distance) our["truth_distance"] = *ours.truth_distance;
      }
    }
    row["ours"] = our;
    report.rows.push_back(row);
  }

  const io::JsonNode claim_texts = paper.at("claims");
  auto text_of = [&](int k) { return k < static_cast<int>(claim_texts.size()) ? claim_texts.at(k).string() : ""; };
  // A pixelised grid's max dL carries its spread over other meshes when that was measured.
  auto dl = [](const OurResult& r) {
    if (!r.present) return std::string("n/a");
    std::string out = fmt(r.max_delta_logl);
    if (r.meshes > 0) {
      out += " (on " + std::to_string(r.meshes) + " other meshes " + fmt(r.mesh_mean) + " +- " + fmt(r.mesh_sd) +
             ", above 5 on " + fmt(100 * r.mesh_fraction_above_5, 0) + "%)";
    }
    return out;
  };
  // ", refined 2.43\" from the truth": said where the refined subhalo is not the injected one.
  auto elsewhere = [](const OurResult& r) {
    return r.truth_distance && !r.found_injected()
               ? ", refined " + fmt(*r.truth_distance, 2) + "\" from the truth (cell " + fmt(r.cell_size, 1) + "\")"
               : std::string();
  };
  // ", refined log10 m200 9.58 [9.42, 9.62] (99%)": the refined mass and its 99% interval, whose
  // width decides how easily a truth falls outside it (ours from 50 live points are narrower than
  // calibrated: results/bench/injection-coverage.md).
  auto refined_mass = [](const OurResult& r) {
    if (r.refine_unconverged)
      return ", refine not converged (its dL " + fmt(r.refine_delta_logl) + " against the grid's " + fmt(r.max_delta_logl) +
             ": rerun it with more live points)";
    return r.refined ? ", refined log10 m200 " + fmt(r.log10_m200_median, 2) + " [" + fmt(r.log10_m200_lo99, 2) + ", " +
                           fmt(r.log10_m200_hi99, 2) + "] (99%)"
                     : std::string();
  };
  // `undecided`: a pixelised grid that decides it lies within its mesh noise of the threshold.
  auto add = [&](int k, bool run, bool holds, const std::string& evidence, bool undecided = false) {
    report.claims.push_back({"C" + std::to_string(k + 1), text_of(k),
                             !run ? "not run" : undecided ? "undecided (mesh noise)" : holds ? "reproduced" : "not reproduced",
                             evidence + (run && undecided ? "; undecided: the maxima on other meshes (mean +- 2 sd) "
                                                            "and this grid's are not all on one side of the threshold"
                                                          : "")});
  };

  {  // C1: a false positive (max dL > 10) for eBPL, pixelised, projection 1, no subhalo.
    const auto r = ours_for("ebpl", "pixelised", 1, "smooth");
    add(0, r.present, r.max_delta_logl > 10,
        "max dL " + dl(r) + " in cell " + (r.present ? cell_text(r) : "n/a") + " (the paper's " +
            paper_cell_of("ebpl", "pixelised", 1, "smooth") + "; needs > 10)",
        !mesh_decides(r, 10));
  }
  {  // C2: no detection (max dL <= 5) for eBPL, pixelised, projection 2, no subhalo.
    const auto r = ours_for("ebpl", "pixelised", 2, "smooth");
    add(1, r.present, r.max_delta_logl <= 5, "max dL " + dl(r) + " (needs <= 5)", !mesh_decides(r, 5));
  }
  {  // C3: projection 1 injected subhaloes detected, mass overestimated by the paper's factor
     // (5 for 5e8, 4 for 5e9: paper-values "mass_bias_factor"; within a factor of 2 of it),
     // truth outside 99%.
    // The detection must be the injected subhalo's, not the smooth data's own false positive
    // in the same place (on our galaxy projection 1's smooth-data signal sits at the
    // injection site): the subhalo data's best cell rises > 10 above that cell on the smooth
    // data. A grid at or below 10 decides the claim without its refine (as C4 and C6).
    const auto a = ours_for("ebpl", "pixelised", 1, "m5e8"), b = ours_for("ebpl", "pixelised", 1, "m5e9");
    const auto smooth = ours_for("ebpl", "pixelised", 1, "smooth");
    const double paper_a = paper_number("ebpl", "pixelised", 1, "m5e8", "mass_bias_factor").value_or(5.0);
    const double paper_b = paper_number("ebpl", "pixelised", 1, "m5e9", "mass_bias_factor").value_or(4.0);
    auto smooth_there = [&](const OurResult& r) -> std::optional<double> {
      const std::size_t k = static_cast<std::size_t>(r.row * r.cells_per_side + r.column);
      if (!smooth.present || !r.present || smooth.cells_per_side != r.cells_per_side || k >= smooth.cell_delta_logl.size())
        return std::nullopt;
      return smooth.cell_delta_logl[k];
    };
    auto holds_for = [&](const OurResult& r, double paper_factor) {
      const double bias = r.mass_bias_factor.value_or(0);
      const auto base = smooth_there(r);
      return r.max_delta_logl > 10 && r.found_injected() && r.truth_in_99.has_value() && !*r.truth_in_99 &&
             bias >= paper_factor / 2 && bias <= paper_factor * 2 && base && r.max_delta_logl - *base > 10;
    };
    auto decided = [&](const OurResult& r) { return r.present && smooth.present && (r.max_delta_logl <= 10 || r.refined); };
    auto case_text = [&](const OurResult& r, double paper_factor) {
      const auto base = smooth_there(r);
      return "dL " + dl(r) + (r.present ? " in cell " + cell_text(r) : std::string()) + " (smooth data there " +
             (base ? fmt(*base) : std::string("n/a")) + "), bias " +
             (r.mass_bias_factor ? fmt(*r.mass_bias_factor, 2) : std::string("n/a")) + " (paper " +
             fmt(paper_factor, 0) + ")" + refined_mass(r) + ", truth in 99%: " +
             (r.truth_in_99 ? (*r.truth_in_99 ? "yes" : "no") : "n/a") + elsewhere(r);
    };
    const bool good_a = decided(a) && holds_for(a, paper_a), good_b = decided(b) && holds_for(b, paper_b);
    const bool run = (decided(a) && decided(b)) || (decided(a) && !good_a) || (decided(b) && !good_b);
    std::string evidence = "5e8: " + case_text(a, paper_a) + "; 5e9: " + case_text(b, paper_b) +
                           " (needs dL > 10 and > 10 above the smooth data's same cell, the refined subhalo within a "
                           "cell of the truth, the truth outside 99% and the mass bias within a factor of 2 of the "
                           "paper's)";
    add(2, run, good_a && good_b, evidence);
  }
  {  // C4: projection 2: 5e9 plausible or detected with the truth inside 99%; 5e8 not detected.
    const auto a = ours_for("ebpl", "pixelised", 2, "m5e8"), b = ours_for("ebpl", "pixelised", 2, "m5e9");
    // A 5e9 grid above 5 is decided by its refine: until that is made the claim has not run.
    const bool run = a.present && b.present && (b.max_delta_logl <= 5 || b.refined);
    const bool holds = run && a.max_delta_logl <= 5 && b.max_delta_logl > 5 && b.found_injected() &&
                       b.truth_in_99.value_or(false);
    add(3, run, holds, "5e8: dL " + dl(a) + " (needs <= 5); 5e9: dL " + dl(b) + refined_mass(b) + elsewhere(b) +
                           " (needs > 5, the refined subhalo within a cell of the truth, truth inside 99%: " +
                           (b.truth_in_99 ? (*b.truth_in_99 ? "yes" : "no") : "not refined") + ")",
        !mesh_decides(a, 5) || !mesh_decides(b, 5));
  }
  {  // C5: the decomposed model gives no false positive anywhere.
    bool run = true, holds = true, contradicted = false, firmly_contradicted = false, undecided = false;
    std::string evidence;
    for (const char* source : {"pixelised", "parametric"}) {
      for (int projection : {1, 2}) {
        const auto r = ours_for("decomposed", source, projection, "smooth");
        run = run && r.present;
        holds = holds && r.present && r.max_delta_logl < 5;
        contradicted = contradicted || (r.present && !(r.max_delta_logl < 5));
        firmly_contradicted = firmly_contradicted || (r.present && !(r.max_delta_logl < 5) && mesh_decides(r, 5));
        undecided = undecided || !mesh_decides(r, 5);
        evidence += std::string(evidence.empty() ? "" : "; ") + source + " p" + std::to_string(projection) +
                    ": dL " + dl(r);
      }
    }
    // "Anywhere": one false positive decides it, whether or not the other cases have run; one
    // beyond its mesh noise decides it whatever the others' noise.
    add(4, run || contradicted, holds, evidence + " (each needs < 5)", undecided && !firmly_contradicted);
  }
  {  // C6: the decomposed model recovers injected masses within 99%; 5e9 detected in both
     // projections. The paper recovers the p1 5e8 subhalo too (plausible, 9.3: "for both cases",
     // §4.2): a 5e8 grid above 5 must then have its truth inside 99% as well; one at or below 5
     // has no mass to test.
    bool run = true, holds = true, contradicted = false;
    std::string evidence;
    for (int projection : {1, 2}) {
      const auto r = ours_for("decomposed", "pixelised", projection, "m5e9");
      const bool decided = r.present && (r.max_delta_logl <= 10 || r.refined);
      const bool good = decided && r.max_delta_logl > 10 && r.found_injected() && r.truth_in_99.value_or(false);
      run = run && decided;
      holds = holds && good;
      contradicted = contradicted || (decided && !good);
      evidence += std::string(evidence.empty() ? "" : "; ") + "5e9 p" + std::to_string(projection) + ": dL " +
                  dl(r) + refined_mass(r) + ", truth in 99%: " + (r.truth_in_99 ? (*r.truth_in_99 ? "yes" : "no") : "n/a") +
                  elsewhere(r);
    }
    const auto light = ours_for("decomposed", "pixelised", 1, "m5e8");
    const bool light_decided = light.present && (light.max_delta_logl <= 5 || light.refined);
    const bool light_good = light_decided && (light.max_delta_logl <= 5 ||
                                              (light.found_injected() && light.truth_in_99.value_or(false)));
    run = run && light_decided;
    holds = holds && light_good;
    contradicted = contradicted || (light_decided && !light_good);
    evidence += "; 5e8 p1: dL " + dl(light) + refined_mass(light) + ", truth in 99%: " +
                (light.truth_in_99 ? (*light.truth_in_99 ? "yes" : "no") : "n/a") + elsewhere(light);
    // One case that fails decides it, whether or not the others have run (as C5).
    add(5, run || contradicted, run && holds, evidence + " (needs each 5e9 at dL > 10, and each refined subhalo "
                                                         "within a cell of the truth and its mass inside 99%)");
  }
  {  // C7: parametric dL an order of magnitude above pixelised ("for Projection 1 ... of order
     // ~250 compared to ~25", §4.1: the eBPL fits of projection 1; within a factor of 2 of 10,
     // which the paper's own three ratios, 11.7, 10.4 and 7.4, meet); eBPL false positive on p2.
    std::vector<double> ratios;
    for (const char* dataset : {"smooth", "m5e8", "m5e9"}) {
      const auto pix = ours_for("ebpl", "pixelised", 1, dataset);
      const auto par = ours_for("ebpl", "parametric", 1, dataset);
      if (pix.present && par.present && par.max_delta_logl > 5) {
        ratios.push_back(par.max_delta_logl / std::max(pix.max_delta_logl, 1.0));
      }
    }
    const auto p2 = ours_for("ebpl", "parametric", 2, "smooth");
    double median = 0;
    if (!ratios.empty()) {
      std::sort(ratios.begin(), ratios.end());
      const std::size_t half = ratios.size() / 2;
      median = ratios.size() % 2 ? ratios[half] : 0.5 * (ratios[half - 1] + ratios[half]);
    }
    const bool run = !ratios.empty() && p2.present;
    add(6, run, run && median >= 5 && p2.max_delta_logl > 10,
        "median eBPL p1 parametric/pixelised dL ratio " + fmt(median) + " over " + std::to_string(ratios.size()) +
            " datasets (needs >= 5: the paper's ~10 within a factor of 2); eBPL parametric p2 no subhalo dL " +
            dl(p2) + " (needs > 10)");
  }
  {  // C8: with a detected 5e9 subhalo, cells away from the truth also rise, yet the truth's
     // cells stay the higher (§4.2 on the decomposed model's Fig. 11, "for both projections":
     // "increases of dL ~10-15 away from the true location"; "fits at the true location infer
     // higher overall log likelihood").
    // "Rise": an offset cell's dL above its own on the smooth data's grid (the subhalo's doing,
    // not the mesh's or the lens model's own false positive there).
    bool run = true, holds = true;
    std::string evidence;
    for (int projection : {1, 2}) {
      const auto r = ours_for("decomposed", "pixelised", projection, "m5e9");
      const auto smooth = ours_for("decomposed", "pixelised", projection, "smooth");
      const bool usable = r.present && r.cells_per_side > 0 && smooth.present &&
                          smooth.cell_delta_logl.size() == r.cell_delta_logl.size();
      run = run && usable;
      if (!usable) {
        holds = false;
        continue;
      }
      const auto [tc, tr] = truth_cell(r);
      double offset_max = -1e300, truth_max = -1e300, offset_rise = -1e300;
      for (std::size_t k = 0; k < r.cell_delta_logl.size(); ++k) {
        const int c = static_cast<int>(k) % r.cells_per_side, w = static_cast<int>(k) / r.cells_per_side;
        const bool at_truth = std::abs(c - tc) <= 1 && std::abs(w - tr) <= 1;
        double& target = at_truth ? truth_max : offset_max;
        target = std::max(target, r.cell_delta_logl[k]);
        if (!at_truth) offset_rise = std::max(offset_rise, r.cell_delta_logl[k] - smooth.cell_delta_logl[k]);
      }
      holds = holds && truth_max > 10 && offset_rise > 5 && truth_max > offset_max;
      evidence += std::string(evidence.empty() ? "" : "; ") + "p" + std::to_string(projection) +
                  ": the truth's cells " + fmt(truth_max) + ", largest away from them " + fmt(offset_max) +
                  ", largest rise away from them over the smooth data's grid " + fmt(offset_rise);
    }
    add(7, run, holds, evidence + " (decomposed + pixelised 5e9 against the smooth data, each projection: a detection "
                                  "(> 10) in the truth's cell or its neighbours, above every cell beyond them, one of "
                                  "which rises > 5 above its smooth-data value)");
  }
  return report;
}

namespace {

// The paper's cell "(column, row)" when it gives one.
std::string paper_cell(const io::Json& paper, const std::string& none) {
  if (!paper.contains("cell")) return none;
  return cell_label(paper["cell"][0].get<int>(), paper["cell"][1].get<int>());
}

// The paper's subhalo mass [median, +, -]: the refined one (68%), else the refined one's 99%
// errors, else the grid's estimate on data without a subhalo; with what it is.
struct PaperMass {
  const io::Json* value = nullptr;
  std::string kind;
};
PaperMass paper_mass(const io::Json& paper) {
  if (paper.contains("refine_log10_m200")) return {&paper["refine_log10_m200"], ""};
  if (paper.contains("refine_log10_m200_99")) return {&paper["refine_log10_m200_99"], " (99%)"};
  if (paper.contains("log10_m200")) return {&paper["log10_m200"], " (grid)"};
  return {};
}

}  // namespace

std::string ClaimsReport::markdown() const {
  std::ostringstream out;
  out << "| model | source | proj. | data | paper max dL | paper cell | paper verdict | paper log10 m200 | our max dL | our cell | "
         "our verdict | our log10 m200 |\n";
  out << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& row : rows) {
    const auto& paper = row["paper"];
    const auto& ours = row["ours"];
    std::string paper_dl = paper.contains("max_dL") ? fmt(paper["max_dL"].get<double>())
                           : paper.contains("max_dL_below") ? "< " + fmt(paper["max_dL_below"].get<double>())
                                                            : "-";
    if (paper.value("approx", false)) paper_dl = "~" + paper_dl;
    const PaperMass mass = paper_mass(paper);
    std::string mass_text = "-";
    if (mass.value) {
      const auto& m = *mass.value;
      mass_text = fmt(m[0].get<double>(), 2) + " +" + fmt(m[1].get<double>(), 2) + " -" + fmt(m[2].get<double>(), 2) + mass.kind;
    }
    out << "| " << row["model"].get<std::string>() << " | " << row["source"].get<std::string>() << " | "
        << row["projection"].get<int>() << " | " << row["dataset"].get<std::string>() << " | " << paper_dl << " | "
        << paper_cell(paper, "-") << " | " << paper.value("verdict", "-") << " | " << mass_text << " | ";
    if (ours["present"].get<bool>()) {
      out << fmt(ours["max_dL"].get<double>());
      if (ours.contains("max_dL_other_meshes")) {
        const auto& noise = ours["max_dL_other_meshes"];
        out << " (other meshes " << fmt(noise["mean"].get<double>()) << " +- " << fmt(noise["sd"].get<double>()) << ")";
      }
      out << " | (" << ours["cell"][0].get<int>() << ", "
          << ours["cell"][1].get<int>() << ") | " << ours["verdict"].get<std::string>() << " | ";
      if (ours.contains("refine_log10_m200")) {
        const auto& m = ours["refine_log10_m200"];
        out << fmt(m[0].get<double>(), 2) << " +" << fmt(m[1].get<double>(), 2) << " -" << fmt(m[2].get<double>(), 2);
      } else {
        out << (ours.value("refine_stale", false)     ? "refine of an earlier grid"
                : ours.contains("refine_unconverged") ? "refine not converged (dL " +
                                                            fmt(ours["refine_unconverged"].get<double>()) + ")"
                                                      : "-");
      }
      out << " |\n";
    } else {
      out << "not run | - | - | - |\n";
    }
  }
  out << "\n| claim | status | evidence |\n| --- | --- | --- |\n";
  for (const auto& claim : claims) {
    out << "| " << claim.text << " | " << claim.status << " | " << claim.evidence << " |\n";
  }
  return out.str();
}

std::string ClaimsReport::latex() const {
  std::ostringstream out;
  out << "\\begin{tabular}{llllrllrrll}\n\\hline\nmodel & source & proj. & data & paper $\\Delta L$ & paper cell & paper verdict & "
         "paper $\\log_{10} m_{200}$ & our $\\Delta L$ & our verdict & our $\\log_{10} m_{200}$\\\\\n\\hline\n";
  for (const auto& row : rows) {
    const auto& paper = row["paper"];
    const auto& ours = row["ours"];
    std::string paper_dl = paper.contains("max_dL") ? fmt(paper["max_dL"].get<double>())
                           : paper.contains("max_dL_below") ? "$<$" + fmt(paper["max_dL_below"].get<double>())
                                                            : "--";
    const PaperMass mass = paper_mass(paper);
    std::string mass_text = "--";
    if (mass.value) {
      const auto& m = *mass.value;
      mass_text = "$" + fmt(m[0].get<double>(), 2) + "^{+" + fmt(m[1].get<double>(), 2) + "}_{-" + fmt(m[2].get<double>(), 2) +
                  "}$" + (mass.kind == " (99%)" ? std::string(" (99\\%)") : mass.kind);
    }
    out << row["model"].get<std::string>() << " & " << row["source"].get<std::string>() << " & "
        << row["projection"].get<int>() << " & " << row["dataset"].get<std::string>() << " & " << paper_dl << " & "
        << paper_cell(paper, "--") << " & " << paper.value("verdict", "--") << " & " << mass_text << " & ";
    if (ours["present"].get<bool>()) {
      out << fmt(ours["max_dL"].get<double>()) << " & " << ours["verdict"].get<std::string>() << " & ";
      if (ours.contains("refine_log10_m200")) {
        const auto& m = ours["refine_log10_m200"];
        out << "$" << fmt(m[0].get<double>(), 2) << "^{+" << fmt(m[1].get<double>(), 2) << "}_{-"
            << fmt(m[2].get<double>(), 2) << "}$";
      } else {
        out << (ours.value("refine_stale", false)     ? "refine of an earlier grid"
                : ours.contains("refine_unconverged") ? "refine not converged"
                                                      : "--");
      }
    } else {
      out << "not run & -- & --";
    }
    out << "\\\\\n";
  }
  out << "\\hline\n\\end{tabular}\n\n\\begin{tabular}{lll}\n\\hline\nclaim & status & evidence\\\\\n\\hline\n";
  // The evidence is plain text: "%" would start a LaTeX comment and "&" a new cell.
  auto escaped = [](const std::string& text) {
    std::string out;
    for (char c : text) {
      if (c == '%' || c == '&' || c == '#' || c == '_') out += '\\';
      out += c;
    }
    return out;
  };
  for (const auto& claim : claims) out << claim.id << " & " << claim.status << " & " << escaped(claim.evidence) << "\\\\\n";
  out << "\\hline\n\\end{tabular}\n";
  return out.str();
}

io::Json ClaimsReport::to_json() const {
  io::Json out = io::make_document("sublens/claims", 1);
  out["results"] = rows;
  io::Json list = io::Json::array();
  for (const auto& claim : claims) {
    list.push_back({{"id", claim.id}, {"claim", claim.text}, {"status", claim.status}, {"evidence", claim.evidence}});
  }
  out["claims"] = list;
  return out;
}

}  // namespace sublens::compare
