#include "io/provenance.hpp"

#include "core/version.hpp"

namespace sublens::io {

namespace {
std::string shell_quote(const std::string& word) {
  if (!word.empty() && word.find_first_of(" \t\n'\"\\$`*?;&|<>()[]{}#~") == std::string::npos) {
    return word;
  }
  std::string quoted = "'";
  for (char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}
}  // namespace

Provenance Provenance::for_tool(const std::string& tool, int argc, const char* const* argv) {
  Provenance provenance;
  provenance.tool = tool;
  provenance.version = core::version();
  provenance.git_commit = core::git_commit();
  for (int i = 0; i < argc; ++i) {
    if (i) provenance.command_line += ' ';
    provenance.command_line += shell_quote(argv[i]);
  }
  return provenance;
}

void Provenance::add_input(const std::string& given_path, const std::string& sha256) {
  inputs.push_back({given_path, sha256});
}

std::string Provenance::text_line() const {
  return "Made by `" + tool + "` " + version + " at commit `" + git_commit + "`: `" + command_line + "`";
}

Json Provenance::to_json() const {
  Json out = Json::object();
  out["tool"] = tool;
  out["version"] = version;
  out["git_commit"] = git_commit;
  out["command_line"] = command_line;
  out["seed"] = seed;
  out["threads"] = threads;
  Json list = Json::array();
  for (const auto& input : inputs) list.push_back({{"path", input.path}, {"sha256", input.sha256}});
  out["inputs"] = list;
  return out;
}

Provenance Provenance::from_json(const JsonNode& node) {
  Provenance provenance;
  provenance.tool = node.at("tool").string();
  provenance.version = node.at("version").string();
  provenance.git_commit = node.at("git_commit").string();
  provenance.command_line = node.at("command_line").string();
  provenance.seed = static_cast<std::uint64_t>(node.at("seed").integer());
  provenance.threads = static_cast<int>(node.at("threads").integer());
  const JsonNode inputs = node.at("inputs");
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    provenance.add_input(inputs.at(i).at("path").string(), inputs.at(i).at("sha256").string());
  }
  return provenance;
}

}  // namespace sublens::io
