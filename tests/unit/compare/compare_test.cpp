#include "compare/compare.hpp"

#include <fstream>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "io/fits.hpp"
#include "support/test_support.hpp"

namespace sublens::compare {
namespace {

TEST(Compare, JsonNumbersByKeyWithRules) {
  const io::Json a = io::Json::parse(R"({"result": {"logz": -100.2, "n": 3, "name": "x"},
                                          "provenance": {"git_commit": "abc"}})");
  const io::Json b = io::Json::parse(R"({"result": {"logz": -100.0, "n": 3, "name": "x"},
                                          "provenance": {"git_commit": "def"}})");
  Tolerances tight = Tolerances::defaults();
  auto report = compare_json(a, b, tight);
  ASSERT_EQ(report.differences.size(), 1u);
  EXPECT_EQ(report.differences[0].key, "result.logz");
  Tolerances loose = Tolerances::defaults();
  loose.rules.insert(loose.rules.begin(), {"*.logz", Tolerance{0.5, 0, false}});
  EXPECT_TRUE(compare_json(a, b, loose).ok());
  // Strings and structure must match exactly.
  const io::Json c = io::Json::parse(R"({"result": {"logz": -100.0, "n": 3, "name": "y", "extra": 1}})");
  report = compare_json(b, c, loose);
  EXPECT_EQ(report.differences.size(), 2u);  // name differs, extra missing in A
}

// A spooled input (stdin, or a pipe like bash's <(...)) is read from a temporary file, but an
// error must name the file as the user gave it.
TEST(Compare, FileErrorsNameTheLabelsGiven) {
  testing::ScratchDir dir;
  std::ofstream(dir.file("spooled.tmp")) << "{";
  std::ofstream(dir.file("b.json")) << "{\"x\": 1}";
  try {
    compare_files(dir.file("spooled.tmp"), dir.file("b.json"), Tolerances::defaults(), "/dev/fd/63", "b.json");
    FAIL() << "accepted a broken JSON file";
  } catch (const core::Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("/dev/fd/63"), std::string::npos) << message;
    EXPECT_EQ(message.find("spooled.tmp"), std::string::npos) << message;
  }
  std::ofstream(dir.file("spooled.tmp")) << "{\"x\": 1}";
  EXPECT_TRUE(compare_files(dir.file("spooled.tmp"), dir.file("b.json"), Tolerances::defaults(), "-", "b.json").ok());
}

TEST(Compare, WithinIsSymmetricAndHandlesNonFinite) {
  EXPECT_TRUE(within(1.0, 1.0 + 1e-10, Tolerance{0, 1e-9, false}));
  EXPECT_FALSE(within(1.0, 1.0 + 1e-8, Tolerance{0, 1e-9, false}));
  EXPECT_TRUE(within(NAN, NAN, Tolerance{}));
  EXPECT_FALSE(within(NAN, 1.0, Tolerance{1e9, 1e9, false}));
  EXPECT_FALSE(within(INFINITY, 1.0, Tolerance{1e9, 1e9, false}));
}

TEST(Compare, FitsImagesByStatistics) {
  testing::ScratchDir dir;
  io::Image image = io::Image::Constant(8, 8, 2.0);
  io::Provenance provenance;
  {
    io::FitsWriter writer(dir.file("a.fits"), provenance);
    writer.add_image("MODEL", image, "", 0.05);
  }
  image(3, 4) += 1e-3;
  {
    io::FitsWriter writer(dir.file("b.fits"), provenance);
    writer.add_image("MODEL", image, "", 0.05);
  }
  Tolerances tolerances = Tolerances::defaults();
  auto report = compare_files(dir.file("a.fits"), dir.file("b.fits"), tolerances);
  ASSERT_EQ(report.differences.size(), 1u);
  EXPECT_NE(report.differences[0].what.find("1 of 64"), std::string::npos) << report.differences[0].what;
  tolerances.rules.insert(tolerances.rules.begin(), {"MODEL", Tolerance{2e-3, 0, false}});
  EXPECT_TRUE(compare_files(dir.file("a.fits"), dir.file("b.fits"), tolerances).ok());
}

}  // namespace
}  // namespace sublens::compare
