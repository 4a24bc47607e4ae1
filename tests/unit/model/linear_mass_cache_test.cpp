// LinearMassCache: the decomposed model's stars from Psi = 1 deflections scaled by Psi equal
// the profiles built per call; anything else is built per call.
#include "model/linear_mass_cache.hpp"

#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "io/json.hpp"

namespace sublens::model {
namespace {

profiles::ProfileSpec spec_of(const io::Json& json) {
  return profiles::parse_profile_spec(io::JsonNode(json, "model.json", "mass"));
}

io::Json stars(double mass_to_light, double radius_break = 0.29) {
  return {{"type", "cored_sersic"}, {"centre", {0.01, -0.02}}, {"q", 0.45}, {"phi", -57.0},
          {"intensity", 0.5},       {"effective_radius", 0.005}, {"sersic_index", 7.5},
          {"radius_break", radius_break}, {"mass_to_light", mass_to_light}};
}

struct Points {
  std::vector<double> x, y;
};

Points ring_points() {
  Points p;
  for (int i = 0; i < 200; ++i) {
    const double r = 0.05 + 0.015 * i, t = 0.7 * i;
    p.x.push_back(r * std::cos(t));
    p.y.push_back(r * std::sin(t));
  }
  return p;
}

void direct(const std::vector<profiles::ProfileSpec>& mass, const Points& p, std::vector<double>& ax,
            std::vector<double>& ay) {
  ax.assign(p.x.size(), 0.0);
  ay.assign(p.x.size(), 0.0);
  for (const auto& spec : mass)
    profiles::make_mass_profile(spec, {})->add_deflections(p.x.data(), p.y.data(), p.x.size(), ax.data(), ay.data());
}

void expect_close(const std::vector<double>& a, const std::vector<double>& b, double relative) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_NEAR(a[k], b[k], relative * std::abs(b[k]) + 1e-15) << k;
}

TEST(LinearMassCache, ScaledStarsEqualTheProfilesBuiltPerCall) {
  const Points p = ring_points();
  const LinearMassCache cache(p.x.data(), p.y.data(), p.x.size());
  const io::Json dark = {{"type", "nfw"}, {"centre", {0.03, 0.01}}, {"q", 0.7}, {"phi", -45.0},
                         {"kappa_s", 0.1}, {"scale_radius", 13.8}};
  for (double psi : {1.0, 0.83, 1.17}) {
    const std::vector<profiles::ProfileSpec> mass = {spec_of(stars(psi)), spec_of(dark)};
    std::vector<double> ax(p.x.size(), 0.0), ay(p.x.size(), 0.0), bx, by;
    cache.add_deflections({}, mass, ax.data(), ay.data());
    direct(mass, p, bx, by);
    // Not bit for bit: a profile built at Psi decomposes Psi kappa, whose amplitudes are
    // Psi times those at 1 only to rounding of the decomposition (measured ~1e-10).
    expect_close(ax, bx, 1e-9);
    expect_close(ay, by, 1e-9);
  }
  EXPECT_NE(cache.unit(0, spec_of(stars(0.9)), {}), nullptr);
  EXPECT_EQ(cache.unit(1, spec_of(dark), {}), nullptr);  // not linear in Psi: built per call
}

TEST(LinearMassCache, AnMgeOfTheLightScalesLikeItsGaussians) {
  // Psi x an MGE = the MGE with every kappa0 times Psi; the cache serves it.
  const Points p = ring_points();
  const LinearMassCache cache(p.x.data(), p.y.data(), p.x.size());
  auto mge = [](double psi, double kappa_scale) {
    return io::Json{{"type", "mge"}, {"centre", {0.01, 0.0}}, {"mass_to_light", psi},
                    {"gaussians", {{{"kappa0", 0.9 * kappa_scale}, {"sigma", 0.05}, {"q", 0.3}, {"phi", 20.0}},
                                   {{"kappa0", 0.2 * kappa_scale}, {"sigma", 0.6}, {"q", 0.8}, {"phi", -40.0}}}}};
  };
  const std::vector<profiles::ProfileSpec> cached = {spec_of(mge(1.0, 1.0))};
  std::vector<double> ax(p.x.size(), 0.0), ay(p.x.size(), 0.0), bx, by;
  cache.add_deflections({}, cached, ax.data(), ay.data());  // fills the cache
  const std::vector<profiles::ProfileSpec> scaled = {spec_of(mge(1.15, 1.0))};
  ASSERT_NE(cache.unit(0, scaled[0], {}), nullptr);
  std::fill(ax.begin(), ax.end(), 0.0);
  std::fill(ay.begin(), ay.end(), 0.0);
  cache.add_deflections({}, scaled, ax.data(), ay.data());
  direct({spec_of(mge(1.0, 1.15))}, p, bx, by);
  expect_close(ax, bx, 1e-12);
  expect_close(ay, by, 1e-12);
  EXPECT_EQ(cache.unit(0, spec_of(mge(1.0, 1.2)), {}), nullptr);  // other Gaussians: built
}

TEST(LinearMassCache, AnotherShapeAtTheSameIndexIsBuiltNotTakenFromTheCache) {
  const Points p = ring_points();
  const LinearMassCache cache(p.x.data(), p.y.data(), p.x.size());
  std::vector<double> ax(p.x.size(), 0.0), ay(p.x.size(), 0.0);
  cache.add_deflections({}, {spec_of(stars(1.0))}, ax.data(), ay.data());
  const std::vector<profiles::ProfileSpec> other = {spec_of(stars(0.9, 0.5))};
  EXPECT_EQ(cache.unit(0, other[0], {}), nullptr);
  std::vector<double> cx(p.x.size(), 0.0), cy(p.x.size(), 0.0), bx, by;
  cache.add_deflections({}, other, cx.data(), cy.data());
  direct(other, p, bx, by);
  expect_close(cx, bx, 1e-15);
  expect_close(cy, by, 1e-15);
}

TEST(LinearMassCache, ConcurrentFirstCallsFillOnce) {
  const Points p = ring_points();
  const LinearMassCache cache(p.x.data(), p.y.data(), p.x.size());
  const std::vector<profiles::ProfileSpec> mass = {spec_of(stars(1.1))};
  std::vector<std::vector<double>> results(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      std::vector<double> ax(p.x.size(), 0.0), ay(p.x.size(), 0.0);
      cache.add_deflections({}, mass, ax.data(), ay.data());
      results[t] = ax;
    });
  for (auto& thread : threads) thread.join();
  for (int t = 1; t < 4; ++t) EXPECT_EQ(results[t], results[0]);
}

}  // namespace
}  // namespace sublens::model
