// GCC's -O2 "very cheap" cost model leaves loops with a remainder scalar: the dynamic model
// for this file (the likelihood calls shear on every ray).
#pragma GCC optimize("vect-cost-model=dynamic")

#include "profiles/shear.hpp"

#include <cmath>

#include "geometry/ellipse.hpp"

namespace sublens::profiles {

void Shear::add_deflections(const double* x, const double* y, std::size_t n, double* alpha_x,
                            double* alpha_y) const {
  const double g1 = gamma1_, g2 = gamma2_;
  for (std::size_t i = 0; i < n; ++i) {
    alpha_x[i] += g1 * x[i] + g2 * y[i];
    alpha_y[i] += g2 * x[i] - g1 * y[i];
  }
}

void Shear::add_convergence(const double* /*x*/, const double* /*y*/, std::size_t /*n*/,
                            double* /*kappa*/) const {}

bool Shear::add_potential(const double* x, const double* y, std::size_t n, double* psi) const {
  for (std::size_t i = 0; i < n; ++i) {
    psi[i] += 0.5 * gamma1_ * (x[i] * x[i] - y[i] * y[i]) + gamma2_ * x[i] * y[i];
  }
  return true;
}

double Shear::magnitude() const { return std::hypot(gamma1_, gamma2_); }

double Shear::angle_degrees() const {
  return 0.5 * std::atan2(gamma2_, gamma1_) / geometry::kDegree;
}

}  // namespace sublens::profiles
