// The shared skeleton of every tool: CLI11 app with the common options (-o/--output, --seed,
// --threads, --quiet, --version), one error handler mapping core::Error kinds to exit codes
// and printing "tool: message", and the run's provenance.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "io/provenance.hpp"

namespace sublens::cli {

// An option that takes a count or an index: "-1" is refused with a readable message (CLI11 would
// wrap it into an unsigned value, and NonNegativeNumber prints the double range).
inline CLI::Validator non_negative_integer() {
  return CLI::Validator(
      [](std::string& value) {
        return !value.empty() && value[0] == '-' ? "got " + value + "; expected a non-negative integer" : std::string();
      },
      "INT>=0");
}

struct CommonOptions {
  std::string output;       // "-" for stdout where the tool supports it
  std::uint64_t seed = 1;   // every random draw derives from it
  int threads = 1;          // worker threads (>= 1)
  bool quiet = false;       // no progress on stderr
};

class Tool {
 public:
  // output_mode: whether -o is required, optional or absent for this tool; kFolder: required,
  // and a folder the tool writes its files into (fit-smooth, grid-search, refine).
  enum class Output { kRequired, kOptional, kNone, kFolder };
  Tool(std::string name, std::string description, int argc, char** argv,
       Output output_mode = Output::kRequired);

  CLI::App& app() { return app_; }
  CommonOptions& common() { return common_; }
  io::Provenance& provenance() { return provenance_; }
  const std::string& name() const { return name_; }

  // Records an input's checksum in the provenance (the tool's InputFile gives the bytes).
  void record_input(const std::string& given_path, const std::string& local_path);

  // Parses argv, then runs body; returns the process exit code. Errors never escape.
  int run(const std::function<void()>& body);

  // The -o folder of an Output::kFolder tool, made when missing: an InputError (before anything
  // is written) for "-" or a path that exists and is not a folder.
  std::string make_output_folder() const;

  // Progress line on stderr unless --quiet.
  void progress(const std::string& line) const;

 private:
  std::string name_;
  CLI::App app_;
  CommonOptions common_;
  io::Provenance provenance_;
  int argc_;
  char** argv_;
};

}  // namespace sublens::cli
