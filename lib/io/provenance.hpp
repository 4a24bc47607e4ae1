// Provenance recorded in every output: tool, version, git commit (dirty or not), full
// command line, seed, threads and the sha256 of each input.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "io/json.hpp"

namespace sublens::io {

struct InputRecord {
  std::string path;
  std::string sha256;
};

struct Provenance {
  std::string tool;
  std::string version;
  std::string git_commit;
  std::string command_line;
  std::uint64_t seed = 0;
  int threads = 1;
  std::vector<InputRecord> inputs;

  // Fills tool, version and commit, and quotes argv into one command line.
  static Provenance for_tool(const std::string& tool, int argc, const char* const* argv);
  void add_input(const std::string& given_path, const std::string& sha256);
  Json to_json() const;
  static Provenance from_json(const JsonNode& node);
  // One line for a text output (Markdown): "Made by `tool` VERSION at commit `C`: `COMMAND`".
  std::string text_line() const;
};

}  // namespace sublens::io
