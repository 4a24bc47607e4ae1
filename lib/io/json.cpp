#include "io/json.hpp"

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

#include "io/atomic_output.hpp"

namespace sublens::io {

using core::DataError;
using core::InputError;
using core::Location;

JsonDocument parse_json(const std::string& text, const std::string& file_label) {
  try {
    return {Json::parse(text), file_label};
  } catch (const nlohmann::json::parse_error& error) {
    throw DataError(Location{file_label, {}}, "not valid JSON",
                    "a parse error at byte " + std::to_string(error.byte),
                    "a JSON document");
  }
}

JsonDocument read_json(const std::string& path, const std::string& label) {
  const std::string& name = label.empty() ? path : label;
  std::string text;
  if (path == "-") {
    std::ostringstream buffer;
    buffer << std::cin.rdbuf();
    text = buffer.str();
  } else {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(Location{name, {}}, "cannot open the file for reading");
    std::ostringstream buffer;
    buffer << in.rdbuf();
    text = buffer.str();
  }
  if (text.empty()) throw DataError(Location{name, {}}, "empty file", {}, "a JSON document");
  return parse_json(text, name);
}

namespace {
// The galaxy and projections files were named "sublens.X", every other "sublens/X": both
// spellings are one schema, so a file copied from either convention is read.
std::string canonical_schema(std::string schema) {
  if (schema.rfind("sublens.", 0) == 0) schema[7] = '/';
  return schema;
}
}  // namespace

void require_schema(const JsonDocument& document, const std::string& schema, int version) {
  const JsonNode root(document);
  if (!root.is_object()) {
    throw DataError(root.where(), "not a JSON object", json_type_name(document.root),
                    "an object with \"schema\": \"" + schema + "\"");
  }
  const std::string found_schema = root.at("schema").string();
  const std::int64_t found_version = root.at("version").integer();
  if (canonical_schema(found_schema) != canonical_schema(schema) || found_version != version) {
    throw DataError(Location{document.file, "schema"}, "wrong schema or version",
                    "\"" + found_schema + "\" version " + std::to_string(found_version),
                    "\"" + schema + "\" version " + std::to_string(version));
  }
}

Json make_document(const std::string& schema, int version) {
  Json document = Json::object();
  document["schema"] = schema;
  document["version"] = version;
  return document;
}

std::string json_type_name(const Json& node) {
  if (node.is_null()) return "null";
  if (node.is_boolean()) return "a boolean";
  if (node.is_number()) return "a number";
  if (node.is_string()) return "a string";
  if (node.is_array()) return "an array";
  return "an object";
}

JsonNode::JsonNode(const Json& node, std::string file, std::string path)
    : node_(&node), file_(std::move(file)), path_(std::move(path)) {}

JsonNode::JsonNode(const JsonDocument& document) : JsonNode(document.root, document.file) {}

bool JsonNode::has(const std::string& key) const {
  return node_->is_object() && node_->contains(key);
}

JsonNode JsonNode::at(const std::string& key) const {
  const std::string child_path = path_.empty() ? key : path_ + "." + key;
  if (!node_->is_object()) {
    throw DataError(where(), "expected an object holding \"" + key + "\"", json_type_name(*node_));
  }
  auto found = node_->find(key);
  if (found == node_->end()) throw DataError(Location{file_, child_path}, "missing key");
  return JsonNode(*found, file_, child_path);
}

JsonNode JsonNode::at(std::size_t index) const {
  const std::string child_path = path_ + "[" + std::to_string(index) + "]";
  if (!node_->is_array()) throw DataError(where(), "expected an array", json_type_name(*node_));
  if (index >= node_->size()) {
    throw DataError(Location{file_, child_path}, "array too short",
                    std::to_string(node_->size()) + " elements");
  }
  return JsonNode((*node_)[index], file_, child_path);
}

std::size_t JsonNode::size() const {
  if (!node_->is_array() && !node_->is_object()) {
    throw DataError(where(), "expected an array or object", json_type_name(*node_));
  }
  return node_->size();
}

double JsonNode::number() const {
  if (!node_->is_number()) throw DataError(where(), "expected a number", json_type_name(*node_));
  const double value = node_->get<double>();
  if (!std::isfinite(value)) {
    throw DataError(where(), "non-finite number", core::to_string_exact(value), "a finite number");
  }
  return value;
}

std::int64_t JsonNode::integer() const {
  if (node_->is_number_integer()) return node_->get<std::int64_t>();
  const double value = number();
  if (std::floor(value) != value) {
    throw DataError(where(), "expected an integer", core::to_string_exact(value));
  }
  return static_cast<std::int64_t>(value);
}

std::string JsonNode::string() const {
  if (!node_->is_string()) throw DataError(where(), "expected a string", json_type_name(*node_));
  return node_->get<std::string>();
}

bool JsonNode::boolean() const {
  if (!node_->is_boolean()) throw DataError(where(), "expected true or false", json_type_name(*node_));
  return node_->get<bool>();
}

std::vector<double> JsonNode::numbers() const {
  if (!node_->is_array()) throw DataError(where(), "expected an array of numbers", json_type_name(*node_));
  std::vector<double> values;
  values.reserve(node_->size());
  for (std::size_t i = 0; i < node_->size(); ++i) values.push_back(at(i).number());
  return values;
}

double JsonNode::number_or(const std::string& key, double fallback) const {
  return has(key) ? at(key).number() : fallback;
}

std::string JsonNode::string_or(const std::string& key, const std::string& fallback) const {
  return has(key) ? at(key).string() : fallback;
}

std::vector<std::string> JsonNode::keys() const {
  std::vector<std::string> names;
  if (!node_->is_object()) return names;
  for (auto it = node_->begin(); it != node_->end(); ++it) names.push_back(it.key());
  return names;
}

void JsonNode::reject_unknown_keys(const std::vector<std::string>& allowed) const {
  for (const auto& key : keys()) {
    bool known = false;
    for (const auto& name : allowed) known = known || name == key;
    if (!known) {
      std::string list;
      for (const auto& name : allowed) list += (list.empty() ? "" : ", ") + name;
      throw DataError(Location{file_, path_.empty() ? key : path_ + "." + key}, "unknown key",
                      "\"" + key + "\"", "one of " + list);
    }
  }
}

void write_json(const std::string& path, const Json& document) {
  write_text_atomic(path, document.dump(2) + "\n");
}

}  // namespace sublens::io
