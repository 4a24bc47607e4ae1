// NFW subhalo parameters from m200 (PyAutoLens convention) and the fast table.
#include <cmath>
#include <numbers>
#include <random>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "cosmology/cosmology.hpp"
#include "io/json.hpp"
#include "support/test_support.hpp"

namespace sublens::cosmology {
namespace {

using sublens::testing::IsClose;

io::JsonNode reference_models() {
  static const io::JsonDocument document =
      io::read_json(sublens::testing::shared_reference("cosmology-nfw.json"));
  return io::JsonNode(document).at("subhalo_NFW_pyautolens_convention_zl0.2_zs2.5").at("models");
}

void expect_matches(const NfwHalo& halo, const io::JsonNode& row) {
  // r200 does not depend on c: round-off agreement with astropy.
  EXPECT_TRUE(IsClose(halo.r200_kpc, row.at("r200_kpc").number(), 1e-9));
  // Everything through c inherits its ~1e-4 difference from colossus (target 1e-3).
  EXPECT_TRUE(IsClose(halo.c200, row.at("c200c").number(), 1e-3));
  EXPECT_TRUE(IsClose(halo.rs_kpc, row.at("rs_kpc").number(), 1e-3));
  EXPECT_TRUE(IsClose(halo.rs_arcsec, row.at("rs_arcsec").number(), 1e-3));
  EXPECT_TRUE(IsClose(halo.rho_s_msun_per_kpc3, row.at("rho_s_Msun_kpc3").number(), 2e-3));
  EXPECT_TRUE(IsClose(halo.kappa_s, row.at("kappa_s").number(), 1e-3));
  // Given the same c, the PyAutoLens formulas are reproduced to round-off.
  const double c_ref = row.at("c200c").number();
  const double delta_c = 200.0 / 3.0 * c_ref * c_ref * c_ref / (std::log(1 + c_ref) - c_ref / (1 + c_ref));
  EXPECT_TRUE(IsClose(delta_c, row.at("delta_c").number(), 1e-12));
}

TEST(CosmologyNfw, MatchesReferencePlanck15) {
  const io::JsonNode rows = reference_models().at("astropy_Planck15");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double m = rows.at(i).at("m200_Msun").number();
    expect_matches(nfw_from_m200(m, 0.2, 2.5, "planck15"), rows.at(i));
  }
}

TEST(CosmologyNfw, MatchesReferencePaperFlatModel) {
  const io::JsonNode rows = reference_models().at("flat_H67.7_Om0.307_noRad");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double m = rows.at(i).at("m200_Msun").number();
    expect_matches(nfw_from_m200(m, 0.2, 2.5, "flat-67.7-0.307"), rows.at(i));
  }
}

// 4 pi int_0^r200 rho(r) r^2 dr = m200, by Gauss-Legendre-free composite Simpson in ln r.
TEST(CosmologyNfw, EnclosedMassIsM200) {
  for (double m : {5e8, 5e9, 3e11}) {
    const NfwHalo halo = nfw_from_m200(m, 0.2, 2.5);
    const double lo = std::log(1e-8 * halo.rs_kpc), hi = std::log(halo.r200_kpc);
    const int n = 20000;
    const double step = (hi - lo) / n;
    double sum = 0.0;
    for (int i = 0; i <= n; ++i) {
      const double r = std::exp(lo + i * step);
      const double x = r / halo.rs_kpc;
      const double f = 4.0 * std::numbers::pi * r * r * r * halo.rho_s_msun_per_kpc3 / (x * (1 + x) * (1 + x));
      sum += f * ((i == 0 || i == n) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0));
    }
    EXPECT_TRUE(IsClose(sum * step / 3.0, m, 1e-8)) << m;
    // Mean density inside r200 is 200 rho_crit(z_lens).
    const double rho_crit = Cosmology::planck15().critical_density_msun_per_kpc3(0.2);
    EXPECT_TRUE(IsClose(m / (4.0 / 3.0 * std::numbers::pi * std::pow(halo.r200_kpc, 3)), 200 * rho_crit, 1e-12));
    EXPECT_TRUE(IsClose(halo.rs_arcsec * Cosmology::planck15().kpc_per_arcsec(0.2), halo.rs_kpc, 1e-12));
  }
}

TEST(CosmologyNfw, TableMatchesDirectEvaluation) {
  const NfwM200Table table(0.2, 2.5);
  std::mt19937 generator(7);
  std::uniform_real_distribution<double> log_mass(4.0, 13.0);
  double worst = 0.0;
  for (int i = 0; i < 60; ++i) {
    const double m = std::pow(10.0, log_mass(generator));
    const NfwHalo fast = table(m), direct = nfw_from_m200(m, 0.2, 2.5);
    for (auto [a, b] : {std::pair{fast.c200, direct.c200}, {fast.kappa_s, direct.kappa_s},
                        {fast.rs_arcsec, direct.rs_arcsec}, {fast.rs_kpc, direct.rs_kpc},
                        {fast.rho_s_msun_per_kpc3, direct.rho_s_msun_per_kpc3}}) {
      worst = testing::worst_of(worst, std::abs(a / b - 1.0));
    }
    EXPECT_EQ(fast.r200_kpc, direct.r200_kpc);
  }
  EXPECT_LT(worst, 1e-6);
  // Range ends and outside the range (direct fallback).
  for (double m : {1e4, 1e13, 1e3, 1e14}) {
    EXPECT_TRUE(IsClose(table(m).kappa_s, nfw_from_m200(m, 0.2, 2.5).kappa_s, 1e-6)) << m;
  }
}

TEST(CosmologyNfw, TableIsThreadSafeAndShared) {
  const NfwM200Table& table = shared_nfw_table(0.2, 2.5);
  EXPECT_EQ(&table, &shared_nfw_table(0.2, 2.5));
  EXPECT_NE(&table, &shared_nfw_table(0.2, 2.5, "flat-67.7-0.307"));
  std::vector<double> serial(400);
  for (int i = 0; i < 400; ++i) serial[i] = table(std::pow(10.0, 6.0 + i * 0.01)).kappa_s;
  std::vector<std::vector<double>> parallel(4, std::vector<double>(400));
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      const NfwM200Table& shared = shared_nfw_table(0.2, 2.5);
      for (int i = 0; i < 400; ++i) parallel[t][i] = shared(std::pow(10.0, 6.0 + i * 0.01)).kappa_s;
    });
  }
  for (auto& thread : threads) thread.join();
  for (int t = 0; t < 4; ++t) EXPECT_EQ(parallel[t], serial);
}

TEST(CosmologyNfw, BadInputs) {
  EXPECT_THROW(nfw_from_m200(-5e8, 0.2, 2.5), core::InputError);
  EXPECT_THROW(nfw_from_m200(std::nan(""), 0.2, 2.5), core::InputError);
  EXPECT_THROW(nfw_from_m200(5e8, 0.2, 0.1), core::InputError);
  EXPECT_THROW(nfw_from_m200(5e8, 0.2, 2.5, "wmap9"), core::InputError);
  EXPECT_THROW(NfwM200Table(0.2, 2.5, "planck15", 8.0, 6.0), core::InputError);
  const NfwM200Table& table = shared_nfw_table(0.2, 2.5);
  EXPECT_THROW(table(0.0), core::InputError);
  EXPECT_THROW(table(-1.0), core::InputError);
}

}  // namespace
}  // namespace sublens::cosmology
