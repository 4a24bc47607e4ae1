// compare: diff two sublens outputs (JSON by key, FITS by statistics) within tolerances,
// or (--claims) write the claims table of our results against the paper's numbers.
// Exit 0 when everything is within tolerance, 5 when something is not.
#include <iostream>

#include "cli/tool.hpp"
#include "core/error.hpp"
#include "compare/claims.hpp"
#include "compare/compare.hpp"
#include "io/atomic_output.hpp"

int main(int argc, char** argv) {
  using namespace sublens;
  cli::Tool tool("compare",
                 "Compare two sublens outputs within per-quantity tolerances (exit 5 when outside), or "
                 "with --claims RESULTS_DIR PAPER_VALUES.json write the claims table to -o PREFIX{.md,.tex,.json}",
                 argc, argv, cli::Tool::Output::kOptional);
  std::string a, b, tolerances_path;
  bool claims = false;
  tool.app().add_option("A", a, "first file (JSON or FITS), or the results folder with --claims")->required();
  tool.app().add_option("B", b, "second file (the reference), or paper-values.json with --claims")->required();
  tool.app().add_option("--tolerances", tolerances_path, "tolerances JSON (sublens/tolerances v1)");
  tool.app().add_flag("--claims", claims, "write the claims table instead of comparing two files");
  tool.app().footer(compare::Tolerances::describe_defaults());
  int exit_code = 0;
  const int status = tool.run([&] {
    if (claims) {
      const auto paper = io::read_json(b);
      const std::string schema = paper.root.is_object() ? paper.root.value("schema", "") : "";
      if (schema != "paper-values/1") {
        throw core::DataError(core::Location{b, "schema"}, "not a paper-values file", "\"" + schema + "\"",
                              "\"paper-values/1\"");
      }
      const auto report = compare::evaluate_claims(a, io::JsonNode(paper));
      const std::string markdown = report.markdown();
      std::cout << markdown;
      if (!tool.common().output.empty() && tool.common().output != "-") {
        const std::string prefix = tool.common().output;
        const std::string made_by = tool.provenance().text_line();
        io::write_text_atomic(prefix + ".md", markdown + "\n" + made_by + "\n");
        io::write_text_atomic(prefix + ".tex", report.latex() + "% " + made_by + "\n");
        io::Json json = report.to_json();
        json["provenance"] = tool.provenance().to_json();
        io::write_json(prefix + ".json", json);
      }
      return;
    }
    io::InputFile file_a(a), file_b(b);
    compare::Tolerances tolerances = compare::Tolerances::defaults();
    if (!tolerances_path.empty()) {
      const auto document = io::read_json(tolerances_path);
      io::require_schema(document, "sublens/tolerances", 1);
      tolerances = compare::Tolerances::from_json(io::JsonNode(document));
    }
    const auto report = compare::compare_files(file_a.local_path(), file_b.local_path(), tolerances,
                                              file_a.given(), file_b.given());
    for (const auto& difference : report.differences) {
      std::cout << difference.key << ": " << difference.what;
      if (!difference.a.empty() || !difference.b.empty()) std::cout << ": A " << difference.a << ", B " << difference.b;
      std::cout << "\n";
    }
    std::cout << "compare: " << report.compared << " quantities compared, "
              << report.differences.size() << " outside tolerance\n";
    if (!report.ok()) exit_code = 5;
  });
  return status ? status : exit_code;
}
