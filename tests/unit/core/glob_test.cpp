#include "core/glob.hpp"

#include <gtest/gtest.h>

namespace sublens::core {
namespace {

TEST(Glob, BracketsAreLiteralStarsAndQuestionMarksWild) {
  EXPECT_TRUE(glob_match("mass[1].*", "mass[1].gamma1"));
  EXPECT_FALSE(glob_match("mass[1].*", "mass1.gamma1"));
  EXPECT_TRUE(glob_match("*centre*", "lens.centre_x"));
  EXPECT_TRUE(glob_match("*.logz", "cells[3].logz"));
  EXPECT_FALSE(glob_match("*.logz", "logz"));
  EXPECT_TRUE(glob_match("e?", "e1"));
  EXPECT_TRUE(glob_match("*", ""));
  EXPECT_FALSE(glob_match("a*b", "ac"));
  EXPECT_TRUE(glob_match("a*b*c", "aXbYbZc"));
}

TEST(Glob, AnyOfSeveralPatterns) {
  const std::vector<std::string> patterns{"stars.*", "dark.*", "shear.*"};
  EXPECT_TRUE(glob_match_any(patterns, "dark.kappa_s"));
  EXPECT_TRUE(glob_match_any(patterns, "stars.mass_to_light"));
  EXPECT_FALSE(glob_match_any(patterns, "source.intensity"));
  EXPECT_FALSE(glob_match_any(patterns, "stars"));
  EXPECT_FALSE(glob_match_any({}, "dark.kappa_s"));
}

}  // namespace
}  // namespace sublens::core
