// Flat LambdaCDM background as astropy's FlatLambdaCDM computes it (notes/cosmology-mge.md §B):
//   E(z)^2 = Om0 (1+z)^3 + Ogamma0 (1+z)^4 [1 + nu(z)] + Ode0,   Ode0 = 1 - Om0 - Ogamma0 - Onu0,
// with photons Ogamma0 = (4 sigma_SB / c^3) Tcmb0^4 / rho_crit0 and neutrinos from the
// Komatsu et al. 2011 (WMAP7, eq. 26) fitting function for massive species:
//   nu(z) = 0.22710731766 (Neff/3) [sum_massive (1 + (0.3173 y_i/(1+z))^1.83)^(1/1.83) + N_massless],
//   y_i = m_i c^2 / (k_B T_nu0), T_nu0 = (4/11)^(1/3) Tcmb0.
// Distances: D_C(z) = (c/H0) int_0^z dz'/E(z'), D_A = D_C/(1+z), D_A(z1,z2) = (D_C(z2)-D_C(z1))/(1+z2)
// (flat only). Units: Mpc, Msun/kpc^3, kpc/arcsec, Msun/kpc^2 (Sigma_cr = c^2/(4 pi G) D_s/(D_d D_ds)).
// Valid for 0 <= z (z < ~1e4 is where the integrand is resolved at the default tolerance).
#include "cosmology/cosmology.hpp"

#include <array>
#include <cmath>
#include <vector>

#include "core/error.hpp"
#include "cosmology/constants.hpp"
#include "cosmology/quadrature.hpp"

namespace sublens::cosmology {

namespace c = constants;

struct Cosmology::Parameters {
  double hubble_constant = 0.0;  // km/s/Mpc
  double omega_matter = 0.0;     // CDM + baryons, massive neutrinos excluded (astropy Om0)
  double omega_photon = 0.0;
  double omega_neutrino = 0.0;  // at z = 0
  double omega_lambda = 0.0;
  double neff_per_species = 0.0;
  int massless_species = 0;
  std::vector<double> massive_y;  // m_i c^2 / (k_B T_nu0)
  double hubble_distance_mpc = 0.0;
  double critical_density0_msun_per_kpc3 = 0.0;

  // Neutrino density relative to photons (Komatsu et al. 2011 eq. 26, as astropy).
  double neutrino_relative_density(double z) const {
    if (omega_photon == 0.0) return 0.0;
    constexpr double kPrefactor = 0.22710731766;  // (7/8) (4/11)^(4/3)
    constexpr double kPower = 1.83;
    constexpr double kInversePower = 0.54644808743;  // 1/1.83 as astropy writes it
    constexpr double kScale = 0.3173;
    double sum = massless_species;
    for (double y : massive_y) sum += std::pow(1.0 + std::pow(kScale * y / (1.0 + z), kPower), kInversePower);
    return kPrefactor * neff_per_species * sum;
  }
  double efunc(double z) const {
    const double zp1 = 1.0 + z;
    const double radiation = omega_photon == 0.0 ? 0.0
                                                 : omega_photon * (1.0 + neutrino_relative_density(z));
    return std::sqrt(zp1 * zp1 * zp1 * (omega_matter + zp1 * radiation) + omega_lambda);
  }
  // Line-of-sight comoving distance between z1 and z2 in Mpc.
  double comoving_distance_mpc(double z1, double z2) const {
    QuadratureSettings settings;
    const double integral = integrate([this](double z) { return 1.0 / efunc(z); }, z1, z2,
                                      settings, "comoving distance");
    return hubble_distance_mpc * integral;
  }
};

namespace {

// H0 in 1/s to rho_crit0 = 3 H0^2 / (8 pi G) in kg/m^3.
double critical_density0_si(double hubble_constant) {
  const double h0_per_s = hubble_constant * 1e3 / c::kMegaparsecM;
  return 3.0 * h0_per_s * h0_per_s / (8.0 * std::numbers::pi * c::kGravitationalConstantSi);
}

void require_redshift(double z, const char* name) {
  if (!std::isfinite(z) || z < 0.0) {
    throw core::InputError(core::Location{"cosmology", name}, "redshift must be finite and >= 0",
                           core::to_string_exact(z), "0 <= z");
  }
}

}  // namespace

Cosmology Cosmology::planck15() {
  auto p = std::make_shared<Parameters>();
  p->hubble_constant = 67.74;
  p->omega_matter = 0.3075;
  constexpr double kTcmb0 = 2.7255;  // K
  constexpr double kNeff = 3.046;
  constexpr std::array<double, 3> kNeutrinoMassesEv = {0.0, 0.0, 0.06};
  const double rho0 = critical_density0_si(p->hubble_constant);
  const double radiation_constant = 4.0 * c::kStefanBoltzmannSi /
                                    (c::kSpeedOfLightMPerS * c::kSpeedOfLightMPerS * c::kSpeedOfLightMPerS);
  p->omega_photon = radiation_constant * std::pow(kTcmb0, 4) / rho0;
  p->neff_per_species = kNeff / 3.0;
  // (4/11)^(1/3): neutrino to photon temperature after e+e- annihilation.
  const double neutrino_temperature = std::cbrt(4.0 / 11.0) * kTcmb0;
  for (double mass : kNeutrinoMassesEv) {
    if (mass == 0.0) {
      ++p->massless_species;
    } else {
      p->massive_y.push_back(mass / (c::kBoltzmannEvPerK * neutrino_temperature));
    }
  }
  p->omega_neutrino = p->omega_photon * p->neutrino_relative_density(0.0);
  p->omega_lambda = 1.0 - p->omega_matter - p->omega_photon - p->omega_neutrino;
  p->hubble_distance_mpc = c::kSpeedOfLightKmPerS / p->hubble_constant;
  p->critical_density0_msun_per_kpc3 = rho0 * std::pow(c::kKiloparsecM, 3) / c::kSolarMassKg;
  Cosmology cosmology;
  cosmology.parameters_ = std::move(p);
  return cosmology;
}

Cosmology Cosmology::flat(double hubble_constant, double omega_matter) {
  if (!std::isfinite(hubble_constant) || hubble_constant <= 0.0) {
    throw core::InputError(core::Location{"cosmology", "H0"}, "Hubble constant must be positive",
                           core::to_string_exact(hubble_constant), "H0 > 0 km/s/Mpc");
  }
  if (!std::isfinite(omega_matter) || omega_matter <= 0.0 || omega_matter > 1.0) {
    throw core::InputError(core::Location{"cosmology", "Om0"},
                           "matter density must be in (0, 1] for a flat model",
                           core::to_string_exact(omega_matter), "0 < Om0 <= 1");
  }
  auto p = std::make_shared<Parameters>();
  p->hubble_constant = hubble_constant;
  p->omega_matter = omega_matter;
  p->omega_lambda = 1.0 - omega_matter;
  p->hubble_distance_mpc = c::kSpeedOfLightKmPerS / hubble_constant;
  p->critical_density0_msun_per_kpc3 =
      critical_density0_si(hubble_constant) * std::pow(c::kKiloparsecM, 3) / c::kSolarMassKg;
  Cosmology cosmology;
  cosmology.parameters_ = std::move(p);
  return cosmology;
}

double Cosmology::hubble_constant() const { return parameters_->hubble_constant; }

double Cosmology::efunc(double z) const {
  require_redshift(z, "z");
  return parameters_->efunc(z);
}

double Cosmology::angular_diameter_distance_mpc(double z) const {
  require_redshift(z, "z");
  return parameters_->comoving_distance_mpc(0.0, z) / (1.0 + z);
}

double Cosmology::angular_diameter_distance_between_mpc(double z1, double z2) const {
  require_redshift(z1, "z1");
  require_redshift(z2, "z2");
  if (z2 < z1) {
    throw core::InputError(core::Location{"cosmology", "z2"},
                           "second redshift must not be below the first",
                           core::to_string_exact(z2), ">= " + core::to_string_exact(z1));
  }
  return parameters_->comoving_distance_mpc(z1, z2) / (1.0 + z2);
}

double Cosmology::critical_density_msun_per_kpc3(double z) const {
  require_redshift(z, "z");
  const double e = parameters_->efunc(z);
  return parameters_->critical_density0_msun_per_kpc3 * e * e;
}

double Cosmology::kpc_per_arcsec(double z) const {
  return angular_diameter_distance_mpc(z) * 1e3 * c::kRadianPerArcsec;
}

double Cosmology::sigma_crit_msun_per_kpc2(double z_lens, double z_source) const {
  require_redshift(z_lens, "z_lens");
  require_redshift(z_source, "z_source");
  if (!(z_source > z_lens)) {
    throw core::InputError(core::Location{"cosmology", "z_source"},
                           "source must be behind the lens", core::to_string_exact(z_source),
                           "> z_lens = " + core::to_string_exact(z_lens));
  }
  // c^2 / (4 pi G) in Msun/kpc.
  const double prefactor = c::kSpeedOfLightMPerS * c::kSpeedOfLightMPerS /
                           (4.0 * std::numbers::pi * c::kGravitationalConstantSi) *
                           c::kKiloparsecM / c::kSolarMassKg;
  const double d_d = angular_diameter_distance_mpc(z_lens) * 1e3;
  const double d_s = angular_diameter_distance_mpc(z_source) * 1e3;
  const double d_ds = angular_diameter_distance_between_mpc(z_lens, z_source) * 1e3;
  return prefactor * d_s / (d_d * d_ds);
}

double Cosmology::sigma_crit_msun_per_arcsec2(double z_lens, double z_source) const {
  const double kpc = kpc_per_arcsec(z_lens);
  return sigma_crit_msun_per_kpc2(z_lens, z_source) * kpc * kpc;
}

namespace {
constexpr const char* kKnownNames = "'planck15' or 'flat-67.7-0.307'";
bool is_known(const std::string& name) { return name == "planck15" || name == "flat-67.7-0.307"; }
}  // namespace

Cosmology cosmology_by_name(const std::string& name) {
  if (name == "planck15") return Cosmology::planck15();
  if (name == "flat-67.7-0.307") return Cosmology::flat(67.7, 0.307);
  throw core::InputError(core::Location{"cosmology", ""}, "unknown name", "'" + name + "'", kKnownNames);
}

void require_known_cosmology_name(const std::string& name, const core::Location& where) {
  if (!is_known(name)) throw core::DataError(where, "unknown cosmology", "'" + name + "'", kKnownNames);
}

}  // namespace sublens::cosmology
