// Classical compressible SPH for an ideal gas (Monaghan 1992, ARA&A 30, 543; Price 2012,
// JCP 231, 759): summation density, the ideal-gas equation of state, the symmetric momentum
// equation and the matching internal-energy equation, with Monaghan's (1992) artificial
// viscosity and Price's (2008, JCP 227, 10040) artificial conductivity.
//
// Energy bookkeeping: the momentum and energy equations share one symmetric pair term
//   A_ij = P_i / rho_i^2 + P_j / rho_j^2 + Pi_ij,
// so that sum_i m_i (v_i . a_i + du_i/dt) = 0 pair by pair (Monaghan 1992, section 2), and the
// conductivity moves u between the two particles of a pair antisymmetrically. The total energy sum
// m (v^2 / 2 + u) is then conserved up to the time-integration error.
//
// Determinism: every sum runs over particle i's neighbour list in its given order and only
// writes into i (no Newton's-third-law scatter), so results do not depend on the rank count.
#pragma once

#include "hybridsph/phase.hpp"
#include "methods/shared/newmark.hpp"

#include <algorithm>
#include <cmath>

namespace hybridsph {

/// Summation density rho_i = sum_j m_j W_ij (i included) and the ideal-gas equation of state
/// P_i = (gamma - 1) rho_i u_i. The sound speed c = sqrt(gamma P / rho) is not stored: the
/// force phase recomputes it from the refreshed P and rho of each neighbour.
///
/// With `predicted` (method.flavour: hybrid, docs/method.md open point 9) the density is the
/// hybrid's (16): the summation at the positions moved by the Newmark displacement (19),
/// dr = v dt + dt^2 ((3 - beta1)/6 a_n + beta1/6 a_(n+1)), where the not-yet-known a_(n+1) is
/// predicted by a_n (the pressure needs this density first), i.e. dr = v dt + a_n dt^2 / 2.
template <int D>
class GasDensity : public Phase<D> {
 public:
  explicit GasDensity(double gamma, bool predicted = false, double beta1 = 1.5)
      : gamma_(gamma), predicted_(predicted), beta1_(beta1) {}
  std::string name() const override {
    return predicted_ ? "gas-density(newmark)+eos" : "gas-density+eos";
  }
  FieldSet fields() const override {
    FieldSet f{Field::Density, Field::Pressure, Field::Energy};
    if (predicted_) f |= FieldSet{Field::Displacement, Field::AccelPrev};
    return f;
  }
  FieldSet refresh_after() const override { return {Field::Density, Field::Pressure}; }

  /// Initial internal energy u = p / ((gamma - 1) rho) from the block's pressure and density
  /// (the stepper stores the seed values in p and rho at set-up). Runs once before the first
  /// step, after its halo build, so u is sent to the ghosts here.
  void prepare(StepContext<D>& ctx) override {
    auto& p = ctx.particles;
    for (std::size_t i = 0; i < p.n_local; ++i)
      p.u[i] = p.kind[i] == Kind::Fluid ? p.p[i] / ((gamma_ - 1.0) * p.rho[i]) : 0.0;
    ctx.refresh_ghosts({Field::Energy});
  }

  void run(StepContext<D>& ctx) override {
    auto& p = ctx.particles;
    const auto& nl = ctx.neighbours;
    const double w0 = ctx.kernel.W(0.0);
    if (predicted_) {
      for (std::size_t i = 0; i < p.n_local; ++i)
        p.dr[i] = p.kind[i] == Kind::Fluid ? hybrid::newmark_displacement(
                                                 p.v[i], p.a_prev[i], p.a_prev[i], ctx.dt, beta1_)
                                           : Vec<D>::Zero();
      ctx.refresh_ghosts({Field::Displacement});
    }
    for (std::size_t i = 0; i < p.n_local; ++i) {
      double sum = p.m[i] * w0;
      if (predicted_) {
        const Vec<D> yi = p.x[i] + p.dr[i];
        nl.for_each(i, [&](std::uint32_t j, std::size_t) {
          sum += p.m[j] * ctx.kernel.W((yi - p.x[j] - p.dr[j]).norm());
        });
      } else {
        nl.for_each(i, [&](std::uint32_t j, std::size_t k) { sum += p.m[j] * nl.w(k); });
      }
      p.rho[i] = sum;
      p.p[i] = p.kind[i] == Kind::Fluid ? (gamma_ - 1.0) * sum * p.u[i] : 0.0;
    }
  }

 private:
  double gamma_;
  bool predicted_;
  double beta1_;
};

struct GasForceParams {
  double gamma = 1.4;
  double alpha = 1.0;         ///< artificial viscosity, linear (bulk) term
  double beta = 2.0;          ///< artificial viscosity, quadratic (von Neumann-Richtmyer) term
  double conductivity = 1.0;  ///< alpha_u of the artificial conductivity (0: off)
  double h = 0.0;             ///< classical smoothing length (support / 2 for the cubic spline)
  double support = 0.0;       ///< support radius (the paper's h in chi)
  bool damped = false;        ///< hybrid flavour: the viscosity times chi of eq. (21)
};

/// Momentum and internal energy of the gas (Monaghan 1992, sections 2 and 4):
///   a_i     = -sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2 + Pi_ij) grad_i W_ij
///   du_i/dt = 1/2 sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2 + Pi_ij) v_ij . grad_i W_ij
///             + sum_j m_j alpha_u v_sig^u (u_i - u_j) / rho_ij F_ij.
/// Pi_ij = (-alpha c_ij mu_ij + beta mu_ij^2) / rho_ij for approaching pairs (v_ij . x_ij < 0)
/// with mu_ij = h v_ij . x_ij / (|x_ij|^2 + 0.01 h^2), bars the pair means (Monaghan 1992,
/// section 4). The conductivity (Price 2008) uses v_sig^u = sqrt(|P_i - P_j| / rho_ij) and
/// F_ij = dW/dr <= 0, so that heat flows from the hotter particle to the colder one.
///
/// Boundary particles are not supported (the gas cases have none): a wall neighbour is skipped.
/// The coefficient alpha is constant: Morris & Monaghan (1997)'s per-particle switch needs a
/// per-particle alpha field that Particles does not have yet (av_switch: true is refused).
/// With `damped` (flavour hybrid) Pi_ij is multiplied by the hybrid's chi_ij of (21), as
/// printed (docs/method.md, open points 8 and 9).
template <int D>
class GasForces : public Phase<D> {
 public:
  explicit GasForces(const GasForceParams& params) : prm_(params) {}
  std::string name() const override { return "gas-momentum+energy"; }
  FieldSet reads() const override { return {Field::Density, Field::Pressure, Field::Energy}; }
  FieldSet fields() const override {
    return {Field::Density, Field::Pressure, Field::Energy, Field::EnergyRate, Field::Acceleration};
  }

  void run(StepContext<D>& ctx) override {
    auto& p = ctx.particles;
    const double h = prm_.h;
    const double eps2 = 0.01 * h * h;
    for (std::size_t i = 0; i < p.n_local; ++i) {
      if (p.kind[i] != Kind::Fluid) continue;
      const double Pi_rho2 = p.p[i] / (p.rho[i] * p.rho[i]);
      const double ci = sound_speed(p.p[i], p.rho[i]);
      Vec<D> acc = Vec<D>::Zero();
      double work = 0.0, heat = 0.0;
      ctx.neighbours.for_each(i, [&](std::uint32_t j, std::size_t) {
        if (p.kind[j] != Kind::Fluid) return;
        const Vec<D> xij = p.x[i] - p.x[j];
        const double r = xij.norm();
        if (r <= 0.0) return;
        const double dWdr = ctx.kernel.dWdr(r);
        const Vec<D> gradW = (dWdr / r) * xij;
        const Vec<D> vij = p.v[i] - p.v[j];
        const double rho_bar = 0.5 * (p.rho[i] + p.rho[j]);

        // Monaghan (1992): only between approaching particles.
        double visc = 0.0;
        const double vx = vij.dot(xij);
        if (vx < 0.0) {
          const double mu = h * vx / (r * r + eps2);
          const double c_bar = 0.5 * (ci + sound_speed(p.p[j], p.rho[j]));
          visc = (-prm_.alpha * c_bar * mu + prm_.beta * mu * mu) / rho_bar;
          if (prm_.damped) visc *= hybrid::chi(vij.norm(), prm_.support, p.rho[i], p.rho[j], r);
        }
        const double A = Pi_rho2 + p.p[j] / (p.rho[j] * p.rho[j]) + visc;
        acc -= (p.m[j] * A) * gradW;
        work += p.m[j] * A * vij.dot(gradW);

        // Price (2008): conductivity driven by the pressure jump (zero in pressure
        // equilibrium, so a contact discontinuity keeps its density jump).
        if (prm_.conductivity > 0.0) {
          const double v_sig_u = std::sqrt(std::abs(p.p[i] - p.p[j]) / rho_bar);
          heat += p.m[j] * prm_.conductivity * v_sig_u * (p.u[i] - p.u[j]) / rho_bar * dWdr;
        }
      });
      p.a[i] += acc;
      p.du[i] += 0.5 * work + heat;
    }
  }

 private:
  double sound_speed(double pressure, double rho) const {
    return std::sqrt(prm_.gamma * std::max(pressure, 0.0) / rho);
  }

  GasForceParams prm_;
};

}  // namespace hybridsph
