// Compare two outputs of the suite within per-quantity tolerances (issue 9 item 3).
// JSON: every number is compared by key path ("result.logz", "cells[3].delta_logl"), strings
// and booleans must match; FITS: every image HDU by statistics of the difference, every
// table column likewise. Tolerances come from a JSON file:
//   {"schema": "sublens/tolerances", "version": 1,
//    "default": {"abs": 1e-12, "rel": 1e-9},
//    "rules": [{"match": "provenance.*", "ignore": true},
//              {"match": "*.logz", "abs": 0.5},
//              {"match": "KAPPA*", "abs": 1e-6, "rel": 1e-4}]}
// The first rule whose glob matches a key path (or an HDU/column name) decides; provenance,
// dates and paths are ignored unless a rule says otherwise.
#pragma once

#include <string>
#include <vector>

#include "io/json.hpp"

namespace sublens::compare {

struct Tolerance {
  double abs = 1e-12;
  double rel = 1e-9;
  bool ignore = false;
};

struct ToleranceRule {
  std::string match;  // fnmatch glob over key paths / HDU names
  Tolerance tolerance;
};

struct Tolerances {
  Tolerance fallback;
  std::vector<ToleranceRule> rules;
  const Tolerance& for_key(const std::string& key) const;
  static Tolerances defaults();
  // For --help: the default tolerance, the keys always ignored and the tolerances file's form.
  static std::string describe_defaults();
  static Tolerances from_json(const io::JsonNode& node);
};

struct Difference {
  std::string key;
  std::string a;
  std::string b;
  std::string what;  // "value", "missing in B", "type", "statistics"
  bool outside = true;
};

struct ComparisonReport {
  std::vector<Difference> differences;  // only those outside tolerance
  std::size_t compared = 0;             // quantities compared
  bool ok() const { return differences.empty(); }
};

ComparisonReport compare_json(const io::Json& a, const io::Json& b, const Tolerances& tolerances);
ComparisonReport compare_fits(const std::string& path_a, const std::string& path_b,
                              const Tolerances& tolerances, const std::string& label_a = {},
                              const std::string& label_b = {});
// Picks JSON or FITS from the file contents; errors name the files by their labels (default:
// their paths).
ComparisonReport compare_files(const std::string& path_a, const std::string& path_b,
                               const Tolerances& tolerances, const std::string& label_a = {},
                               const std::string& label_b = {});

bool within(double a, double b, const Tolerance& tolerance);

}  // namespace sublens::compare
