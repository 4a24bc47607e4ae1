// Flat LambdaCDM distances, critical densities and NFW subhalo parameters.
// API fixed here so that other modules can code against it; implemented in lib/cosmology/*.cpp
// (astropy Planck15 with photons and one 0.06 eV neutrino: notes/cosmology-mge.md §B;
//  Ludlow et al. 2016 c(M) as colossus 'ludlow16' for its 'planck15': notes §A.3;
//  NFW parameters as the paper's software: notes/pyautolens.md §3.2).
#pragma once

#include <memory>
#include <string>

#include "core/error.hpp"

namespace sublens::cosmology {

class Cosmology {
 public:
  // astropy Planck15: H0 67.74, Om0 0.3075, Tcmb 2.7255, Neff 3.046, m_nu = 0, 0, 0.06 eV.
  static Cosmology planck15();
  // The paper's printed flat model (no radiation): H0 67.7, Om0 0.307.
  static Cosmology flat(double hubble_constant, double omega_matter);

  double hubble_constant() const;  // km/s/Mpc
  double angular_diameter_distance_mpc(double z) const;
  double angular_diameter_distance_between_mpc(double z1, double z2) const;
  double critical_density_msun_per_kpc3(double z) const;
  double kpc_per_arcsec(double z) const;
  double sigma_crit_msun_per_kpc2(double z_lens, double z_source) const;
  double sigma_crit_msun_per_arcsec2(double z_lens, double z_source) const;
  // E(z) = H(z)/H0
  double efunc(double z) const;

 private:
  struct Parameters;
  std::shared_ptr<const Parameters> parameters_;
};

// "planck15" or "flat-67.7-0.307"; InputError naming the value otherwise.
Cosmology cosmology_by_name(const std::string& name);
// A model file's "cosmology" checked where it is read: DataError at `where` (its file and key)
// unless cosmology_by_name knows the name.
void require_known_cosmology_name(const std::string& name, const core::Location& where);

// Ludlow et al. 2016 concentration c200c as colossus 'ludlow16' with its 'planck15'
// cosmology, for a mass in Msun/h (colossus units).
double ludlow16_concentration(double m200_msun_per_h, double z);

struct NfwHalo {
  double m200_msun;
  double c200;
  double r200_kpc;
  double rs_kpc;
  double rs_arcsec;
  double rho_s_msun_per_kpc3;
  double kappa_s;
};

// As the paper's software (PyAutoLens kappa_s_and_scale_radius_for_ludlow): c from
// colossus-planck15 with the mass multiplied by h; rho_crit, Sigma_cr and distances from the
// named cosmology; untruncated.
NfwHalo nfw_from_m200(double m200_msun, double z_lens, double z_source,
                      const std::string& cosmology_name = "planck15");

// Fast path for likelihood loops: tabulated once per (z_lens, z_source, cosmology) over
// log10 m200 in [lo, hi], accurate to 1e-6 relative against nfw_from_m200, thread-safe.
// (Implementation: a spline of ln sigma(M) plus colossus's grid root, ~0.5 us a call, ~0.3 s to
// build; a mass outside [lo, hi] is evaluated directly, ~1-4 ms, never extrapolated.)
class NfwM200Table {
 public:
  NfwM200Table(double z_lens, double z_source, const std::string& cosmology_name = "planck15",
               double log10_m200_min = 4.0, double log10_m200_max = 13.0);
  NfwHalo operator()(double m200_msun) const;

 private:
  struct Data;
  std::shared_ptr<const Data> data_;
};

// Shared tables, one per distinct (z_lens, z_source, cosmology), built on first use.
const NfwM200Table& shared_nfw_table(double z_lens, double z_source,
                                     const std::string& cosmology_name = "planck15");

}  // namespace sublens::cosmology
