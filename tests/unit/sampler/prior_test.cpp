#include "sampler/prior.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "support/test_support.hpp"

namespace sublens::sampler {
namespace {

using testing::IsClose;

io::Json parse(const std::string& text) { return io::Json::parse(text); }

Prior from_text(const std::string& text) {
  const io::Json json = parse(text);
  return parse_prior(io::JsonNode(json, "model.json", "mass[0].q"));
}

// Phi from erfc, written here independently of the library.
double phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// to_unit is from_unit's inverse for every kind, in the bulk and in the far tails of a
// truncated normal (both truncation branches), and clamps outside the support.
TEST(SamplerPrior, ToUnitInvertsFromUnit) {
  const Prior priors[] = {Prior::uniform(-2, 3), Prior::log_uniform(0.01, 100), Prior::gaussian(0.3, 0.05),
                          Prior::gaussian(0.3, 0.05, 0.2, 0.5), Prior::gaussian(0.0, 1.0, 4.0, 9.0)};
  for (const Prior& prior : priors) {
    for (double u : {1e-9, 1e-4, 0.1, 0.37, 0.5, 0.9, 1 - 1e-6}) {
      EXPECT_NEAR(prior.to_unit(prior.from_unit(u)), u, 1e-9 * std::max(u, 1e-3)) << prior.to_json().dump() << " u " << u;
    }
  }
  EXPECT_EQ(Prior::uniform(-2, 3).to_unit(-5), 0.0);
  EXPECT_EQ(Prior::uniform(-2, 3).to_unit(7), 1.0);
  EXPECT_EQ(Prior::log_uniform(0.01, 100).to_unit(-1), 0.0);
  EXPECT_EQ(Prior::gaussian(0.3, 0.05, 0.2, 0.5).to_unit(0.6), 1.0);
  EXPECT_EQ(Prior::fixed(1.5).to_unit(1.5), 0.0);
}

TEST(SamplerPrior, UniformAndLogUniformInvertTheirCdf) {
  const Prior u = from_text(R"({"uniform": [-2, 3]})");
  const Prior l = from_text(R"({"log_uniform": [0.01, 100]})");
  for (double x : {0.0, 0.1, 0.5, 0.77, 1.0}) {
    EXPECT_TRUE(IsClose(u.from_unit(x), -2 + 5 * x, 1e-15, 1e-15));
    // CDF of log-uniform: ln(v/a)/ln(b/a)
    EXPECT_TRUE(IsClose(std::log(l.from_unit(x) / 0.01) / std::log(1e4), x, 1e-13, 1e-14));
  }
  EXPECT_TRUE(IsClose(u.log_density(0.3), -std::log(5.0), 1e-15));
  EXPECT_EQ(u.log_density(3.5), -std::numeric_limits<double>::infinity());
}

TEST(SamplerPrior, TruncatedGaussianInvertsItsCdfIncludingFarTails) {
  struct Case { double mu, sigma, a, b; };
  for (const Case c : {Case{0, 1, -1, 2}, Case{1, 0.5, -10, 10}, Case{0, 1, 6, 9},
                       Case{0, 1, -9, -6}}) {
    const Prior g = Prior::gaussian(c.mu, c.sigma, c.a, c.b);
    const double alpha = (c.a - c.mu) / c.sigma, beta = (c.b - c.mu) / c.sigma;
    for (double u : {0.001, 0.2, 0.5, 0.8, 0.999}) {
      const double v = g.from_unit(u);
      ASSERT_GE(v, c.a);
      ASSERT_LE(v, c.b);
      const double z = (v - c.mu) / c.sigma;
      // Truncated CDF, in the survival form for the upper tail so digits survive.
      double cdf;
      if (alpha > 0) {
        const double sa = phi(-alpha), sb = phi(-beta);
        cdf = (sa - phi(-z)) / (sa - sb);
      } else {
        cdf = (phi(z) - phi(alpha)) / (phi(beta) - phi(alpha));
      }
      EXPECT_TRUE(IsClose(cdf, u, 1e-9, 1e-10)) << "mu " << c.mu << " a " << c.a << " u " << u;
    }
  }
  EXPECT_TRUE(IsClose(normal_quantile(0.975), 1.959963984540054, 1e-14));
  EXPECT_TRUE(IsClose(normal_quantile(1e-10), -6.361340902404056, 1e-13));
}

TEST(SamplerPrior, ParsesEveryDesignForm) {
  EXPECT_TRUE(from_text("0.25").is_fixed());
  EXPECT_EQ(from_text(R"({"fixed": 1.5})").from_unit(0.3), 1.5);
  const Prior g = from_text(R"({"gaussian": [0, 0.1], "limits": [-1, 1]})");
  EXPECT_EQ(g.kind, Prior::Kind::kGaussian);
  EXPECT_EQ(g.a, -1);
  EXPECT_EQ(g.b, 1);
  const Prior open = from_text(R"({"gaussian": [2, 3]})");
  EXPECT_TRUE(std::isinf(open.a) && std::isinf(open.b));
  // Round trip through to_json.
  const io::Json back = g.to_json();
  const Prior again = parse_prior(io::JsonNode(back, "x"));
  EXPECT_EQ(again.from_unit(0.3), g.from_unit(0.3));
}

TEST(SamplerPrior, RejectsBadSpecsNamingTheKey) {
  const char* bad[] = {
      R"({"uniform": [3, 1]})",         R"({"uniform": [1]})",
      R"({"uniform": "a"})",            R"({"log_uniform": [0, 1]})",
      R"({"log_uniform": [-1, 1]})",    R"({"gaussian": [0, -1], "limits": [-1, 1]})",
      R"({"gaussian": [0, 1], "limits": [1, -1]})",
      R"({"gaussian": [0, 1], "limits": [50, 60]})",
      R"({"uniform": [0, 1], "fixed": 2})", R"({"uniform": [0, 1], "scale": 2})",
      R"({"beta": [1, 2]})",            R"("uniform")",
      R"({"fixed": "x"})",              R"({})"};
  for (const char* text : bad) {
    try {
      from_text(text);
      ADD_FAILURE() << "accepted " << text;
    } catch (const core::DataError& error) {
      EXPECT_NE(std::string(error.what()).find("model.json[mass[0].q"), std::string::npos)
          << error.what();
    }
  }
}

}  // namespace
}  // namespace sublens::sampler
