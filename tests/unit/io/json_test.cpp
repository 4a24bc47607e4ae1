#include "io/json.hpp"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "support/test_support.hpp"

namespace sublens::io {
namespace {

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(Json, SchemaMismatchNamesBoth) {
  testing::ScratchDir dir;
  write(dir.file("a.json"), R"({"schema": "sublens/model", "version": 2})");
  const auto document = read_json(dir.file("a.json"));
  try {
    require_schema(document, "sublens/model", 1);
    FAIL() << "accepted the wrong version";
  } catch (const core::DataError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("version 2"), std::string::npos) << message;
    EXPECT_NE(message.find("version 1"), std::string::npos) << message;
    EXPECT_NE(message.find("a.json"), std::string::npos) << message;
  }
  EXPECT_THROW(require_schema(document, "sublens/result", 2), core::DataError);
  EXPECT_NO_THROW(require_schema(document, "sublens/model", 2));
  // "sublens.X" (the galaxy and projections files) and "sublens/X" are one schema.
  EXPECT_NO_THROW(require_schema(document, "sublens.model", 2));
  write(dir.file("p.json"), R"({"schema": "sublens/projections", "version": 1})");
  EXPECT_NO_THROW(require_schema(read_json(dir.file("p.json")), "sublens.projections", 1));
  EXPECT_THROW(require_schema(read_json(dir.file("p.json")), "sublens.galaxy", 1), core::DataError);
}

TEST(Json, TruncatedFileIsDataError) {
  testing::ScratchDir dir;
  write(dir.file("t.json"), R"({"schema": "sublens/model", "vers)");
  EXPECT_THROW(read_json(dir.file("t.json")), core::DataError);
  write(dir.file("e.json"), "");
  EXPECT_THROW(read_json(dir.file("e.json")), core::DataError);
  EXPECT_THROW(read_json(dir.file("missing.json")), core::InputError);
}

TEST(Json, KeyPathsInMessages) {
  const auto document = parse_json(R"({"mass": [{"q": "round"}, {"q": 0.5}]})", "m.json");
  const JsonNode root(document);
  EXPECT_DOUBLE_EQ(root.at("mass").at(1).at("q").number(), 0.5);
  try {
    root.at("mass").at(0).at("q").number();
    FAIL();
  } catch (const core::DataError& e) {
    EXPECT_NE(std::string(e.what()).find("m.json[mass[0].q]"), std::string::npos) << e.what();
  }
  try {
    root.at("mass").at(1).at("phi");
    FAIL();
  } catch (const core::DataError& e) {
    EXPECT_NE(std::string(e.what()).find("mass[1].phi"), std::string::npos) << e.what();
  }
  EXPECT_THROW(root.at("mass").at(5), core::DataError);
}

TEST(Json, UnknownKeysRejected) {
  const auto document = parse_json(R"({"a": 1, "typo": 2})", "k.json");
  EXPECT_THROW(JsonNode(document).reject_unknown_keys({"a", "b"}), core::DataError);
  EXPECT_NO_THROW(JsonNode(document).reject_unknown_keys({"a", "typo"}));
}

TEST(Json, AtomicWriteLeavesNoTemporary) {
  testing::ScratchDir dir;
  Json document = make_document("sublens/test", 1);
  document["value"] = 3.25;
  write_json(dir.file("out.json"), document);
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1);
  const auto back = read_json(dir.file("out.json"));
  EXPECT_NO_THROW(require_schema(back, "sublens/test", 1));
  EXPECT_DOUBLE_EQ(JsonNode(back).at("value").number(), 3.25);
}

}  // namespace
}  // namespace sublens::io
