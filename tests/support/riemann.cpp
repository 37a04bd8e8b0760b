// Exact Riemann solver for the ideal-gas Euler equations, after Toro (2009) chapter 4:
// pressure functions (4.6)-(4.7), Newton iteration for p* (4.44), sampling (section 4.5).
#include "support/riemann.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hybridsph::riemann {
namespace {

void check_state(const GasState& w, const char* side) {
  if (!(w.rho > 0) || !std::isfinite(w.rho))
    throw std::invalid_argument(std::string(side) + ".rho must be positive");
  if (!(w.p > 0) || !std::isfinite(w.p))
    throw std::invalid_argument(std::string(side) + ".p must be positive");
  if (!std::isfinite(w.u)) throw std::invalid_argument(std::string(side) + ".u must be finite");
}

void check_gamma(double gamma) {
  if (!(gamma > 1.0) || !std::isfinite(gamma)) throw std::invalid_argument("gamma must exceed 1");
}

// f_K(p) of Toro (4.6)-(4.7) and its derivative: the velocity jump across the K wave.
struct PressureFunction {
  double value;
  double slope;
};

PressureFunction pressure_function(double p, const GasState& w, double gamma) {
  const double a = sound_speed(w, gamma);
  if (p > w.p) {  // shock: Rankine-Hugoniot
    const double A = 2.0 / ((gamma + 1.0) * w.rho);
    const double B = (gamma - 1.0) / (gamma + 1.0) * w.p;
    const double root = std::sqrt(A / (p + B));
    return {(p - w.p) * root, root * (1.0 - 0.5 * (p - w.p) / (p + B))};
  }
  // rarefaction: isentropic, Riemann invariant
  const double z = (gamma - 1.0) / (2.0 * gamma);
  const double ratio = p / w.p;
  return {2.0 * a / (gamma - 1.0) * (std::pow(ratio, z) - 1.0),
          std::pow(ratio, -(gamma + 1.0) / (2.0 * gamma)) / (w.rho * a)};
}

// Two-rarefaction approximation (Toro 4.46): exact when both waves are rarefactions and a
// good start otherwise.
double initial_guess(const GasState& l, const GasState& r, double gamma) {
  const double z = (gamma - 1.0) / (2.0 * gamma);
  const double al = sound_speed(l, gamma);
  const double ar = sound_speed(r, gamma);
  const double num = al + ar - 0.5 * (gamma - 1.0) * (r.u - l.u);
  const double den = al / std::pow(l.p, z) + ar / std::pow(r.p, z);
  return std::pow(num / den, 1.0 / z);
}

// Density behind the K wave at pressure p* (Toro 4.50, 4.53).
double star_density(double p_star, const GasState& w, double gamma) {
  const double ratio = p_star / w.p;
  if (p_star > w.p) {
    const double g6 = (gamma - 1.0) / (gamma + 1.0);
    return w.rho * (ratio + g6) / (g6 * ratio + 1.0);
  }
  return w.rho * std::pow(ratio, 1.0 / gamma);
}

// Sampling for a point left of (or on) the contact, x_over_t <= u*. The right side reuses it
// on the mirrored problem (x -> -x, u -> -u), which maps right waves onto left ones.
GasState sample_left_of_contact(const GasState& w, double p_star, double u_star, double gamma,
                                double x_over_t) {
  const double a = sound_speed(w, gamma);
  const double ratio = p_star / w.p;
  if (p_star > w.p) {
    const double shock =
        w.u - a * std::sqrt((gamma + 1.0) / (2.0 * gamma) * ratio + (gamma - 1.0) / (2.0 * gamma));
    if (x_over_t <= shock) return w;
    return {star_density(p_star, w, gamma), u_star, p_star};
  }
  const double head = w.u - a;
  if (x_over_t <= head) return w;
  const double a_star = a * std::pow(ratio, (gamma - 1.0) / (2.0 * gamma));
  const double tail = u_star - a_star;
  if (x_over_t > tail) return {star_density(p_star, w, gamma), u_star, p_star};
  // inside the fan (Toro 4.56)
  const double c = 2.0 / (gamma + 1.0) + (gamma - 1.0) / ((gamma + 1.0) * a) * (w.u - x_over_t);
  return {w.rho * std::pow(c, 2.0 / (gamma - 1.0)),
          2.0 / (gamma + 1.0) * (a + 0.5 * (gamma - 1.0) * w.u + x_over_t),
          w.p * std::pow(c, 2.0 * gamma / (gamma - 1.0))};
}

GasState mirror(const GasState& w) {
  return {w.rho, -w.u, w.p};
}

}  // namespace

double sound_speed(const GasState& w, double gamma) {
  return std::sqrt(gamma * w.p / w.rho);
}

double internal_energy(const GasState& w, double gamma) {
  return w.p / ((gamma - 1.0) * w.rho);
}

StarState solve_star(const GasState& left, const GasState& right, double gamma) {
  check_gamma(gamma);
  check_state(left, "left");
  check_state(right, "right");
  const double du = right.u - left.u;
  const double critical =
      2.0 * (sound_speed(left, gamma) + sound_speed(right, gamma)) / (gamma - 1.0);
  if (!(critical > du))
    throw std::domain_error("riemann: the initial data generate vacuum (u_R - u_L >= " +
                            std::to_string(critical) + ")");

  // F(p) = f_L(p) + f_R(p) + du is increasing and concave in p, F(0) < 0 when there is no
  // vacuum. Newton, kept inside a bracket [lo, hi] with F(lo) < 0 < F(hi), bisecting when a
  // step would leave it, converges from any start.
  auto F = [&](double p) {
    const PressureFunction fl = pressure_function(p, left, gamma);
    const PressureFunction fr = pressure_function(p, right, gamma);
    return PressureFunction{fl.value + fr.value + du, fl.slope + fr.slope};
  };
  double lo = 0.0;
  double hi = std::max(left.p, right.p);
  while (F(hi).value < 0) hi *= 2.0;
  double p = std::min(std::max(initial_guess(left, right, gamma), 1e-300), hi);
  StarState star;
  for (int it = 1; it <= 200; ++it) {
    star.iterations = it;
    const PressureFunction f = F(p);
    if (f.value == 0) break;
    (f.value < 0 ? lo : hi) = p;
    double next = p - f.value / f.slope;
    if (!(next >= lo && next <= hi)) next = 0.5 * (lo + hi);
    const double change = std::abs(next - p) / (0.5 * (next + p));
    p = next;
    if (change < 1e-15) break;
  }
  star.p = p;
  star.u = 0.5 * (left.u + right.u) + 0.5 * (pressure_function(p, right, gamma).value -
                                             pressure_function(p, left, gamma).value);
  star.rho_l = star_density(p, left, gamma);
  star.rho_r = star_density(p, right, gamma);
  star.left = p > left.p ? Wave::Shock : Wave::Rarefaction;
  star.right = p > right.p ? Wave::Shock : Wave::Rarefaction;
  return star;
}

GasState sample(const GasState& left, const GasState& right, const StarState& star, double gamma,
                double x_over_t) {
  if (x_over_t <= star.u) return sample_left_of_contact(left, star.p, star.u, gamma, x_over_t);
  return mirror(sample_left_of_contact(mirror(right), star.p, -star.u, gamma, -x_over_t));
}

GasState sample(const GasState& left, const GasState& right, double gamma, double x_over_t) {
  return sample(left, right, solve_star(left, right, gamma), gamma, x_over_t);
}

std::vector<GasState> exact_profile(const GasState& left, const GasState& right, double gamma,
                                    double x0, double t, const std::vector<double>& x) {
  if (!(t >= 0) || !std::isfinite(t)) throw std::invalid_argument("t must be >= 0");
  const StarState star = solve_star(left, right, gamma);
  std::vector<GasState> out;
  out.reserve(x.size());
  for (double xk : x) {
    if (t == 0)
      out.push_back(xk < x0 ? left : right);
    else
      out.push_back(sample(left, right, star, gamma, (xk - x0) / t));
  }
  return out;
}

}  // namespace hybridsph::riemann
