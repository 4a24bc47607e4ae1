// JSON files with a schema name and an integer version, read with key-path-aware accessors
// so every error names the file and the key (e.g. "model.json[mass[0].q]").
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.hpp"

namespace sublens::io {

// Ordered so that outputs keep the key order a reader expects.
using Json = nlohmann::ordered_json;

struct JsonDocument {
  Json root;
  std::string file;  // as given; "-" for stdin
};

// Reads and parses a JSON file ("-" reads stdin); DataError names the file and position.
// label: the name errors give the file (default: path), e.g. the name a spooled input was given.
JsonDocument read_json(const std::string& path, const std::string& label = {});
JsonDocument parse_json(const std::string& text, const std::string& file_label);

// Refuses a document whose "schema" or integer "version" differs, naming both.
void require_schema(const JsonDocument& document, const std::string& schema, int version);
// A fresh object that starts with "schema" and "version".
Json make_document(const std::string& schema, int version);

// A read-only view of one node that remembers where it came from.
class JsonNode {
 public:
  JsonNode(const Json& node, std::string file, std::string path = {});
  explicit JsonNode(const JsonDocument& document);

  bool has(const std::string& key) const;
  JsonNode at(const std::string& key) const;  // DataError when missing
  JsonNode at(std::size_t index) const;
  std::size_t size() const;  // array or object size
  bool is_object() const { return node_->is_object(); }
  bool is_array() const { return node_->is_array(); }
  bool is_number() const { return node_->is_number(); }
  bool is_string() const { return node_->is_string(); }

  double number() const;         // any JSON number, must be finite
  std::int64_t integer() const;  // an integer-valued number
  std::string string() const;
  bool boolean() const;
  std::vector<double> numbers() const;  // an array of finite numbers

  // Convenience with defaults for optional keys.
  double number_or(const std::string& key, double fallback) const;
  std::string string_or(const std::string& key, const std::string& fallback) const;

  std::vector<std::string> keys() const;
  // DataError naming the first key not in `allowed`.
  void reject_unknown_keys(const std::vector<std::string>& allowed) const;

  const Json& raw() const { return *node_; }
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  core::Location where() const { return {file_, path_}; }

 private:
  const Json* node_;
  std::string file_;
  std::string path_;
};

// Pretty-printed (2 spaces) atomic write; "-" writes stdout.
void write_json(const std::string& path, const Json& document);
// Short type name for messages ("number", "string", ...).
std::string json_type_name(const Json& node);

}  // namespace sublens::io
