// Exact Riemann solver for the one-dimensional Euler equations of an ideal gas (Toro,
// "Riemann Solvers and Numerical Methods for Fluid Dynamics", 3rd ed., 2009, chapter 4): the
// reference solution the Sod shock-tube runs are compared against.
#pragma once

#include <vector>

namespace hybridsph::riemann {

/// Primitive state: density, velocity, pressure.
struct GasState {
  double rho;
  double u;
  double p;
};

enum class Wave { Shock, Rarefaction };

/// The star region between the two nonlinear waves (Toro section 4.2).
struct StarState {
  double p = 0;      ///< p*, common to both sides of the contact
  double u = 0;      ///< u*, the contact speed
  double rho_l = 0;  ///< density left of the contact
  double rho_r = 0;  ///< density right of the contact
  Wave left = Wave::Rarefaction;
  Wave right = Wave::Rarefaction;
  int iterations = 0;  ///< Newton iterations used
};

/// Sound speed sqrt(gamma p / rho).
double sound_speed(const GasState& w, double gamma);

/// Specific internal energy e = p / ((gamma - 1) rho).
double internal_energy(const GasState& w, double gamma);

/// Solves for the star state. Throws std::invalid_argument for rho <= 0, p <= 0 or
/// gamma <= 1, and std::domain_error when the data generate vacuum (Toro eq. 4.40).
StarState solve_star(const GasState& left, const GasState& right, double gamma);

/// The self-similar solution at x / t (the initial discontinuity at x = 0).
GasState sample(const GasState& left, const GasState& right, double gamma, double x_over_t);

/// Same, reusing a star state already solved for these data.
GasState sample(const GasState& left, const GasState& right, const StarState& star, double gamma,
                double x_over_t);

/// The solution at time t >= 0 at the points x, for a discontinuity initially at x0.
/// At t = 0 it returns the initial data (left for x < x0, right for x >= x0).
std::vector<GasState> exact_profile(const GasState& left, const GasState& right, double gamma,
                                    double x0, double t, const std::vector<double>& x);

}  // namespace hybridsph::riemann
