#include "compare/compare.hpp"

#include "core/glob.hpp"

#include <cmath>
#include <sstream>
#include <fstream>

#include "core/error.hpp"
#include "io/fits.hpp"

namespace sublens::compare {

using core::to_string_exact;

const Tolerance& Tolerances::for_key(const std::string& key) const {
  for (const auto& rule : rules) {
    if (core::glob_match(rule.match, key)) return rule.tolerance;
  }
  return fallback;
}

Tolerances Tolerances::defaults() {
  Tolerances tolerances;
  for (const char* pattern : {"provenance", "provenance.*", "*.provenance.*", "*wall_s*",
                              "*wall_time*", "*.path", "date"}) {
    tolerances.rules.push_back({pattern, Tolerance{0, 0, true}});
  }
  return tolerances;
}

std::string Tolerances::describe_defaults() {
  const Tolerances tolerances = defaults();
  std::ostringstream out;
  out << "Numbers agree when |a - b| <= max(abs, rel * max(|a|, |b|)); by default abs = "
      << tolerances.fallback.abs << ", rel = " << tolerances.fallback.rel << ".\nAlways ignored (keys, globs):";
  for (const auto& rule : tolerances.rules) out << " " << rule.match;
  out << "\n--tolerances T.json: {\"schema\": \"sublens/tolerances\", \"version\": 1, \"default\": {\"abs\": A, "
         "\"rel\": R}, \"rules\": [{\"match\": \"posterior.*.median\", \"abs\": 0.01}, {\"match\": \"samples\", "
         "\"ignore\": true}, ...]}; the first matching rule decides (keys as a.b[0].c, FITS HDU names).";
  return out.str();
}

Tolerances Tolerances::from_json(const io::JsonNode& node) {
  Tolerances tolerances;
  auto read = [](const io::JsonNode& item, Tolerance base) {
    item.reject_unknown_keys({"match", "abs", "rel", "ignore"});
    base.abs = item.number_or("abs", base.abs);
    base.rel = item.number_or("rel", base.rel);
    if (item.has("ignore")) base.ignore = item.at("ignore").boolean();
    if (base.abs < 0 || base.rel < 0) {
      throw core::DataError(item.where(), "negative tolerance", {}, "abs >= 0 and rel >= 0");
    }
    return base;
  };
  node.reject_unknown_keys({"schema", "version", "default", "rules"});
  if (node.has("default")) tolerances.fallback = read(node.at("default"), tolerances.fallback);
  if (node.has("rules")) {
    const io::JsonNode rules = node.at("rules");
    for (std::size_t i = 0; i < rules.size(); ++i) {
      tolerances.rules.push_back({rules.at(i).at("match").string(),
                                  read(rules.at(i), tolerances.fallback)});
    }
  }
  // The built-in ignores come after the user's rules, so a rule can still compare them.
  for (const auto& rule : defaults().rules) tolerances.rules.push_back(rule);
  return tolerances;
}

bool within(double a, double b, const Tolerance& tolerance) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  if (std::isinf(a) || std::isinf(b)) return a == b;
  return std::abs(a - b) <= std::max(tolerance.abs, tolerance.rel * std::max(std::abs(a), std::abs(b)));
}

namespace {

void walk(const io::Json& a, const io::Json& b, const std::string& key, const Tolerances& tolerances,
          ComparisonReport& report) {
  const Tolerance& tolerance = tolerances.for_key(key.empty() ? "." : key);
  if (tolerance.ignore) return;
  auto child = [&](const std::string& name) { return key.empty() ? name : key + "." + name; };
  if (a.is_object() && b.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      const std::string name = child(it.key());
      if (!b.contains(it.key())) {
        if (!tolerances.for_key(name).ignore) report.differences.push_back({name, "present", "", "missing in B"});
        continue;
      }
      walk(it.value(), b.at(it.key()), name, tolerances, report);
    }
    for (auto it = b.begin(); it != b.end(); ++it) {
      const std::string name = child(it.key());
      if (!a.contains(it.key()) && !tolerances.for_key(name).ignore) {
        report.differences.push_back({name, "", "present", "missing in A"});
      }
    }
    return;
  }
  if (a.is_array() && b.is_array()) {
    if (a.size() != b.size()) {
      report.differences.push_back({key, std::to_string(a.size()) + " elements",
                                    std::to_string(b.size()) + " elements", "array length"});
      return;
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
      walk(a[i], b[i], key + "[" + std::to_string(i) + "]", tolerances, report);
    }
    return;
  }
  if (a.is_number() && b.is_number()) {
    ++report.compared;
    const double x = a.get<double>(), y = b.get<double>();
    if (!within(x, y, tolerance)) {
      report.differences.push_back({key, to_string_exact(x), to_string_exact(y),
                                    "value (abs " + to_string_exact(tolerance.abs) + ", rel " +
                                        to_string_exact(tolerance.rel) + ")"});
    }
    return;
  }
  ++report.compared;
  if (a.type() != b.type()) {
    report.differences.push_back({key, io::json_type_name(a), io::json_type_name(b), "type"});
  } else if (a != b) {
    report.differences.push_back({key, a.dump(), b.dump(), "value"});
  }
}

bool looks_like_fits(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[9] = {0};
  in.read(head, 9);
  return std::string(head, 9) == "SIMPLE  =";
}

}  // namespace

ComparisonReport compare_json(const io::Json& a, const io::Json& b, const Tolerances& tolerances) {
  ComparisonReport report;
  walk(a, b, "", tolerances, report);
  return report;
}

ComparisonReport compare_fits(const std::string& path_a, const std::string& path_b,
                              const Tolerances& tolerances, const std::string& label_a,
                              const std::string& label_b) {
  ComparisonReport report;
  const io::FitsReader a(path_a, label_a), b(path_b, label_b);
  const auto names_a = a.hdu_names(), names_b = b.hdu_names();
  for (const auto& name : names_b) {
    bool found = false;
    for (const auto& other : names_a) found = found || other == name;
    if (!found && !tolerances.for_key(name).ignore) report.differences.push_back({name, "", "present", "HDU missing in A"});
  }
  for (const auto& name : names_a) {
    const Tolerance& tolerance = tolerances.for_key(name);
    if (tolerance.ignore) continue;
    if (!b.has_hdu(name)) {
      report.differences.push_back({name, "present", "", "HDU missing in B"});
      continue;
    }
    // Images: the largest pixel difference against max(abs, rel * the larger |pixel|);
    // tables: the same per column.
    auto compare_arrays = [&](const std::string& key, const double* x, const double* y, std::size_t n,
                              std::size_t m) {
      ++report.compared;
      if (n != m) {
        report.differences.push_back({key, std::to_string(n) + " values", std::to_string(m) + " values", "size"});
        return;
      }
      double worst = 0, worst_scale = 0, sum2 = 0;
      std::size_t outside = 0;
      for (std::size_t i = 0; i < n; ++i) {
        if (!within(x[i], y[i], tolerance)) ++outside;
        const double d = std::abs(x[i] - y[i]);
        if (std::isfinite(d)) sum2 += d * d;
        if (d > worst) {
          worst = d;
          worst_scale = std::max(std::abs(x[i]), std::abs(y[i]));
        }
      }
      if (outside) {
        // An array's summary is one statement, not an A and a B.
        report.differences.push_back(
            {key, "", "",
             std::to_string(outside) + " of " + std::to_string(n) + " values outside (abs " +
                 to_string_exact(tolerance.abs) + ", rel " + to_string_exact(tolerance.rel) + "): max |A-B| " +
                 to_string_exact(worst) + " at |value| " + to_string_exact(worst_scale) + ", rms |A-B| " +
                 to_string_exact(n ? std::sqrt(sum2 / n) : 0.0)});
      }
    };
    bool is_table = false;
    try {
      const io::Image x = a.read_image(name);
      const io::Image y = b.read_image(name);
      if (x.rows() != y.rows() || x.cols() != y.cols()) {
        report.differences.push_back({name, std::to_string(x.cols()) + "x" + std::to_string(x.rows()),
                                      std::to_string(y.cols()) + "x" + std::to_string(y.rows()), "image shape"});
        continue;
      }
      compare_arrays(name, x.data(), y.data(), static_cast<std::size_t>(x.size()),
                     static_cast<std::size_t>(y.size()));
    } catch (const core::DataError&) {
      is_table = true;
    }
    if (is_table) {
      const io::Table x = a.read_table(name), y = b.read_table(name);
      for (const auto& column : x.columns) {
        const std::string key = name + "." + column.name;
        const Tolerance& column_tolerance = tolerances.for_key(key);
        if (column_tolerance.ignore) continue;
        const io::TableColumn* other = y.find(column.name);
        if (!other) {
          report.differences.push_back({key, "present", "", "column missing in B"});
          continue;
        }
        compare_arrays(key, column.values.data(), other->values.data(), column.values.size(),
                       other->values.size());
      }
    }
  }
  return report;
}

ComparisonReport compare_files(const std::string& path_a, const std::string& path_b,
                               const Tolerances& tolerances, const std::string& label_a,
                               const std::string& label_b) {
  const std::string& name_a = label_a.empty() ? path_a : label_a;
  const std::string& name_b = label_b.empty() ? path_b : label_b;
  const bool fits_a = looks_like_fits(path_a), fits_b = looks_like_fits(path_b);
  if (fits_a != fits_b) {
    throw core::InputError(core::Location{name_b, {}}, "the two files are of different kinds",
                           fits_b ? "FITS" : "not FITS", fits_a ? "FITS like " + name_a : "JSON like " + name_a);
  }
  if (fits_a) return compare_fits(path_a, path_b, tolerances, name_a, name_b);
  return compare_json(io::read_json(path_a, name_a).root, io::read_json(path_b, name_b).root, tolerances);
}

}  // namespace sublens::compare
