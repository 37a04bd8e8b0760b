// The paper's two per-pair formulas that more than one method uses: the damping factor chi of
// the damped viscosity (21) and the Newmark displacement (19) behind the displacement density
// (16) of the hybrid and of the gas method's hybrid flavour. Pure numerics.
#pragma once

#include <cmath>

namespace hybridsph::hybrid {

/// Newmark's interpolation parameter beta1 of (19) when a method does not set one (1.5:
/// average acceleration).
inline constexpr double kDefaultBeta1 = 1.5;

// --- damped viscosity factor and Newmark step (eqs. 19, 21; docs/paper.md points 7, 8) ---------

/// Eq. (21): chi = exp(-2 |dv| / (cbrt(h) sqrt(rho_i rho_j) R)), dv = |v_j - v_i|. Evaluated
/// as printed, in whatever units the caller passes (SI in the solver); the exponent is not
/// dimensionless (docs/method.md). chi(0) = 1; requires h, rho_i, rho_j, R > 0.
inline double chi(double dv, double h, double rho_i, double rho_j, double R) {
  if (dv == 0.0) return 1.0;  // also avoids 0/0 for coincident particles
  return std::exp(-2.0 * std::abs(dv) / (std::cbrt(h) * std::sqrt(rho_i * rho_j) * R));
}

/// Eq. (19) read with (17)-(18) (docs/paper.md point 7):
///     dr = v dt + dt^2 [ (3 - beta1)/6 a_n + beta1/6 a_{n+1} ],
/// i.e. Newmark's displacement with beta = beta1 / 6 (beta1 = 1.5: average acceleration;
/// beta1 = 0: the Taylor step v dt + a_n dt^2 / 2). Works for double and Eigen vectors.
template <class Vec>
Vec newmark_displacement(const Vec& v, const Vec& a_n, const Vec& a_np1, double dt, double beta1) {
  const double w_n = (3.0 - beta1) / 6.0;
  const double w_np1 = beta1 / 6.0;
  return Vec(v * dt + (dt * dt) * (w_n * a_n + w_np1 * a_np1));
}

}  // namespace hybridsph::hybrid
