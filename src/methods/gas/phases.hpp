// Compressible SPH for an ideal gas, in the form of Price (2012, JCP 231, 759, "Smoothed
// particle hydrodynamics and magnetohydrodynamics", sections 2-4) and Price et al. (2018, PASA
// 35, e031, "Phantom", section 2.2):
//   - adaptive smoothing lengths: rho_i = sum_j m_j W(r_ij, H_i) with rho_i H_i^D = m_i C^D
//     (C = kernel.support, the support radius in units of the local spacing (m / rho)^(1/D);
//     Price's eta = C / 2 for the cubic spline and Wendland C2, C / 3 for the quintic), solved
//     per particle by Newton-Raphson (Price 2012, section 2.4), with the grad-h correction
//     Omega_i = 1 + H_i / (D rho_i) sum_j m_j dW_ij/dH_i (Springel & Hernquist 2002, MNRAS 333,
//     649) in the momentum and energy equations; or one fixed support radius (Omega = 1);
//   - the ideal-gas equation of state P = (gamma - 1) rho u;
//   - artificial viscosity in Phantom's form q_i = -rho_i v_sig,i w_ij / 2 for approaching pairs
//     (w_ij = v_ij . x_ij / r < 0), v_sig,i = alpha_i c_i + beta |w_ij|, with a constant alpha or
//     a per-particle alpha from Morris & Monaghan (1997, JCP 136, 41) or Cullen & Dehnen (2010,
//     MNRAS 408, 669);
//   - Price's (2008, JCP 227, 10040) artificial conductivity, v_sig^u = sqrt(|P_i - P_j| / rho_ij).
//
// Energy bookkeeping: the pair term of the momentum equation of i is
//   -m_j [(P_i + q_i) / (Omega_i rho_i^2) F_i + (P_j + q_j) / (Omega_j rho_j^2) F_j] x_ij / r,
// F_i = dW/dr(r, H_i), and du_i/dt gets m_j (P_i + q_i) / (Omega_i rho_i^2) F_i w_ij, so that
// sum_i m_i (v_i . a_i + du_i/dt) = 0 pair by pair (Price 2012, eqs. 35-38); the conductivity
// moves u between the two particles of a pair antisymmetrically. The total energy
// sum m (v^2 / 2 + u) is then conserved up to the time-integration error.
//
// Reflecting walls: a walled face of the domain box is a mirror. Every fluid particle within a
// support radius of the face sees the mirror images of its neighbours and of itself (same mass,
// density, pressure, energy, H, Omega, alpha; the velocity component normal to the face
// reversed), so the face is a free-slip wall through which no mass or energy passes (the images
// do no net work). An image is never closer to i than its original (|x_i - R x_j| >= |x_i -
// x_j|), so the images of i's list are all the images within the list's radius. The scene's
// boundary particles are not used by this method.
//
// Determinism: every sum runs over particle i's neighbour list in its given order, then over the
// images in a fixed order, and only writes into i (no Newton's-third-law scatter), so results do
// not depend on the rank count.
#pragma once

#include "hybridsph/phase.hpp"
#include "methods/shared/newmark.hpp"

#include <mpi.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace hybridsph {

enum class GasSwitch { None, MorrisMonaghan, CullenDehnen };

/// W, dW/dr and dW/dH of one kernel shape at any support radius H (W = sigma f(r/H) / H^D).
template <int D>
class ScaledKernel {
 public:
  explicit ScaledKernel(KernelKind kind) : unit_(kind, 1.0) {}
  double W(double r, double H) const { return unit_.W(r / H) / std::pow(H, D); }
  double dWdr(double r, double H) const { return unit_.dWdr(r / H) / std::pow(H, D + 1); }
  /// dW/dH = -(D W + r dW/dr) / H.
  double dWdH(double r, double H) const {
    const double q = r / H;
    return -(D * unit_.W(q) + q * unit_.dWdr(q)) / std::pow(H, D + 1);
  }

 private:
  SmoothingKernel<D> unit_;
};

/// The walled faces of the domain box that act as mirrors (gas only).
template <int D>
struct GasMirrors {
  std::array<bool, 2 * D> wall{};  ///< [2k]: low face of axis k, [2k + 1]: high face
  Vec<D> lo = Vec<D>::Zero(), hi = Vec<D>::Zero();
  bool any() const {
    return std::any_of(wall.begin(), wall.end(), [](bool b) { return b; });
  }

  /// For particle position x and radius R: per axis, the face whose mirror is within reach
  /// (+1 high, -1 low, 0 none).
  std::array<int, D> faces(const Vec<D>& x, double R) const {
    std::array<int, D> f{};
    for (int k = 0; k < D; ++k) {
      if (wall[2 * k] && x[k] - lo[k] < R)
        f[k] = -1;
      else if (wall[2 * k + 1] && hi[k] - x[k] < R)
        f[k] = +1;
    }
    return f;
  }
  /// The image of (x, v) reflected on the faces of `mask` (bit k: axis k) chosen by `f`.
  void reflect(const std::array<int, D>& f, unsigned mask, Vec<D>& x, Vec<D>& v) const {
    for (int k = 0; k < D; ++k) {
      if (!(mask & (1u << k))) continue;
      const double face = f[k] < 0 ? lo[k] : hi[k];
      x[k] = 2.0 * face - x[k];
      v[k] = -v[k];
    }
  }
};

/// Everything the two gas phases share.
template <int D>
struct GasSetup {
  double gamma = 1.4;
  bool adaptive = true;       ///< adaptive H_i (rho H^D = m C^D) or one fixed support
  double C = 2.4;             ///< H_i = C (m_i / rho_i)^(1/D) (kernel.support)
  double H_fixed = 0.0;       ///< fixed-h support radius; with adaptive h: the cap H_max
  double kfac = 2.0;          ///< support radius / classical smoothing length (2 or 3)
  double alpha = 1.0;         ///< alpha without a switch; alpha_max with one
  double alpha_min = 0.1;     ///< the switch's floor
  double beta = 2.0;          ///< quadratic term of v_sig
  double conductivity = 1.0;  ///< alpha_u (0: off)
  GasSwitch av_switch = GasSwitch::None;
  bool predicted = false;  ///< hybrid flavour: density at the Newmark-predicted positions
  bool damped = false;     ///< hybrid flavour: q times chi_ij of eq. (21)
  double beta1 = 1.5;      ///< hybrid flavour: Newmark beta1
  double cfl = 0.25;       ///< dt_i = cfl 2 h_i / v_sig,i (at rest: cfl h / c)
  KernelKind kernel = KernelKind::Cubic;
  GasMirrors<D> mirrors;
};

/// Calls f(j, y_j, w_j, flip) for every fluid neighbour j of local particle i (position y_j =
/// pos(j), velocity w_j = vel(j)) and then for the mirror images of i and of its neighbours on
/// the walled faces within `reach` of i. `pos` gives the positions used (x, or x + dr), `vel`
/// the velocities; `flip` is +-1 per component (-1 where the image reverses a vector).
template <int D, class Pos, class Vel, class F>
void for_each_gas_pair(const Particles<D>& p, const NeighbourList<D>& nl, const GasMirrors<D>& m,
                       std::size_t i, double reach, Pos&& pos, Vel&& vel, F&& f) {
  const Vec<D> same = Vec<D>::Ones();
  nl.for_each(i, [&](std::uint32_t j, std::size_t) {
    if (p.kind[j] == Kind::Fluid) f(j, pos(j), vel(j), same);
  });
  if (!m.any()) return;
  const auto faces = m.faces(pos(i), reach);
  unsigned active = 0;
  for (int k = 0; k < D; ++k)
    if (faces[k] != 0) active |= 1u << k;
  if (active == 0) return;
  for (unsigned mask = 1; mask < (1u << D); ++mask) {
    if ((mask & ~active) != 0) continue;
    Vec<D> flip = Vec<D>::Ones();
    for (int k = 0; k < D; ++k)
      if (mask & (1u << k)) flip[k] = -1.0;
    auto image = [&](std::uint32_t j) {
      Vec<D> y = pos(j), w = vel(j);
      m.reflect(faces, mask, y, w);
      f(j, y, w, flip);
    };
    image(static_cast<std::uint32_t>(i));
    nl.for_each(i, [&](std::uint32_t j, std::size_t) {
      if (p.kind[j] == Kind::Fluid) image(j);
    });
  }
}

/// Density, smoothing length, grad-h term, div v, the viscosity switch and the equation of state.
///
/// Adaptive H (Price 2012, section 2.4): Newton-Raphson on f(H) = rho_sum(H) - m (C / H)^D,
/// f'(H) = sum_j m_j dW_ij/dH + D m (C/H)^D / H, from the previous step's H, each step clamped
/// to [0.8 H, 1.25 H], to a relative change below 1e-10; H is capped at H_max (the neighbour
/// lists' radius: a particle whose support would exceed it keeps H_max and Omega = 1, like
/// SWIFT's h_max). Then Omega_i and div v_i = -(1 / (Omega_i rho_i)) sum_j m_j v_ij . grad
/// W_ij(H_i).
///
/// Switches (alpha_i on [alpha_min, alpha]):
///   Morris & Monaghan (1997): d alpha/dt = -(alpha - alpha_min) / tau + max(-div v, 0)
///     (alpha_max - alpha), tau = h / (0.1 c) (h = H / kfac), integrated implicitly over dt;
///   Cullen & Dehnen (2010), as in Phantom (Price et al. 2018, eqs. 47-49): A = max(-d(div v)/dt,
///     0) (time difference of div v over the last step), alpha_loc = alpha_max H^2 A / (c^2 +
///     H^2 A); alpha = alpha_loc if larger, else alpha_loc + (alpha - alpha_loc) exp(-dt / tau),
///     tau = h / (0.1 c). In 1D the Balsara-type limiter of Cullen & Dehnen is 1 and omitted.
template <int D>
class GasDensity : public Phase<D> {
 public:
  explicit GasDensity(const GasSetup<D>& s) : s_(s), W_(s.kernel) {}
  std::string name() const override {
    return s_.predicted ? "gas-density(newmark)+eos" : "gas-density+eos";
  }
  FieldSet fields() const override {
    FieldSet f{Field::Density, Field::Pressure, Field::Energy,     Field::Smoothing,
               Field::Omega,   Field::AvAlpha,  Field::DivVelocity};
    if (s_.predicted) f |= FieldSet{Field::Displacement, Field::AccelPrev};
    return f;
  }
  FieldSet refresh_after() const override {
    return {Field::Density, Field::Pressure, Field::Smoothing, Field::Omega, Field::AvAlpha};
  }
  bool wall_neighbours() const override { return false; }
  bool cached_w() const override { return false; }
  bool cached_g() const override { return false; }

  /// Initial internal energy u = p / ((gamma - 1) rho) from the block's pressure and density
  /// (the stepper stores the seed values in p and rho at set-up), the first guess of H from the
  /// seed density, alpha at its floor (or alpha without a switch). Runs once before the first
  /// step, after its halo build, so u is sent to the ghosts here.
  void prepare(StepContext<D>& ctx) override {
    auto& p = ctx.particles;
    for (std::size_t i = 0; i < p.n_local; ++i) {
      const bool fluid = p.kind[i] == Kind::Fluid;
      p.u[i] = fluid ? p.p[i] / ((s_.gamma - 1.0) * p.rho[i]) : 0.0;
      p.h[i] = s_.adaptive && fluid
                   ? std::min(s_.C * std::pow(p.m[i] / p.rho[i], 1.0 / D), s_.H_fixed)
                   : s_.H_fixed;
      p.omega[i] = 1.0;
      p.alpha[i] = s_.alpha;  // the switch starts at its ceiling: the initial discontinuity
      p.div_v[i] = 0.0;
    }
    ctx.refresh_ghosts({Field::Energy});
  }

  void run(StepContext<D>& ctx) override {
    auto& p = ctx.particles;
    const auto& nl = ctx.neighbours;
    const double Hcap = std::min(s_.H_fixed, ctx.kernel.support());
    if (s_.predicted) {
      for (std::size_t i = 0; i < p.n_local; ++i)
        p.dr[i] = p.kind[i] == Kind::Fluid ? hybrid::newmark_displacement(
                                                 p.v[i], p.a_prev[i], p.a_prev[i], ctx.dt, s_.beta1)
                                           : Vec<D>::Zero();
      ctx.refresh_ghosts({Field::Displacement});
    }
    auto pos = [&](std::uint32_t j) -> Vec<D> {
      return s_.predicted ? Vec<D>(p.x[j] + p.dr[j]) : p.x[j];
    };
    auto vel = [&](std::uint32_t j) -> const Vec<D>& { return p.v[j]; };
    double max_iterations = 0.0, capped = 0.0;
    for (std::size_t i = 0; i < p.n_local; ++i) {
      if (p.kind[i] != Kind::Fluid) {
        p.rho[i] = p.p[i] = 0.0;
        continue;
      }
      const Vec<D> xi = pos(static_cast<std::uint32_t>(i));
      const double mi = p.m[i];
      // rho_sum(H) and d rho_sum / dH over the pairs and images within H.
      auto sums = [&](double H) {
        double rho = mi * W_.W(0.0, H), drho = mi * W_.dWdH(0.0, H);
        for_each_gas_pair(p, nl, s_.mirrors, i, H, pos, vel,
                          [&](std::uint32_t j, const Vec<D>& y, const Vec<D>&, const Vec<D>&) {
                            const double r = (xi - y).norm();
                            if (r >= H) return;
                            rho += p.m[j] * W_.W(r, H);
                            drho += p.m[j] * W_.dWdH(r, H);
                          });
        return std::pair{rho, drho};
      };
      double H = s_.adaptive ? std::min(p.h[i], Hcap) : s_.H_fixed;
      bool at_cap = !s_.adaptive;
      if (s_.adaptive) {
        int it = 0;
        for (; it < 100; ++it) {
          const auto [rho, drho] = sums(H);
          const double rho_h = mi * std::pow(s_.C / H, D);
          const double f = rho - rho_h, fp = drho + D * rho_h / H;
          double Hn = fp > 0 ? H - f / fp : (f > 0 ? 0.8 * H : 1.25 * H);
          Hn = std::clamp(Hn, 0.8 * H, 1.25 * H);
          at_cap = Hn >= Hcap;
          if (at_cap) Hn = Hcap;
          const bool done = std::abs(Hn - H) <= 1e-10 * H;
          H = Hn;
          if (done || (at_cap && f < 0)) break;
        }
        max_iterations = std::max(max_iterations, static_cast<double>(it + 1));
        if (at_cap) capped += 1.0;
      }
      const auto [rho, drho] = sums(H);
      p.h[i] = H;
      p.rho[i] = rho;
      p.omega[i] = at_cap ? 1.0 : 1.0 + H * drho / (D * rho);
      p.p[i] = (s_.gamma - 1.0) * rho * p.u[i];
      // div v with the grad-h term (Price 2012, eq. 54 with Omega).
      double div = 0.0;
      for_each_gas_pair(p, nl, s_.mirrors, i, H, pos, vel,
                        [&](std::uint32_t j, const Vec<D>& y, const Vec<D>& w, const Vec<D>&) {
                          const Vec<D> xij = xi - y;
                          const double r = xij.norm();
                          if (r <= 0.0 || r >= H) return;
                          div += p.m[j] * (p.v[i] - w).dot(xij) * W_.dWdr(r, H) / r;
                        });
      div = -div / (p.omega[i] * rho);
      update_alpha(p, i, div, ctx.dt);
      p.div_v[i] = div;
    }
    if (s_.adaptive) {
      ctx.counters.max["h_iterations"] = max_iterations;
      ctx.counters.sum["h_capped"] = capped;
    }
    last_dt_ = ctx.dt;
  }

  std::map<std::string, double> saved_state() const override { return {{"last_dt", last_dt_}}; }
  void restore_state(const std::map<std::string, double>& s) override {
    if (auto it = s.find("last_dt"); it != s.end()) last_dt_ = it->second;
  }

 private:
  void update_alpha(Particles<D>& p, std::size_t i, double div, double dt) const {
    if (s_.av_switch == GasSwitch::None) return;
    const double c = std::sqrt(s_.gamma * std::max(p.p[i], 0.0) / p.rho[i]);
    const double h = p.h[i] / s_.kfac;
    const double inv_tau = 0.1 * c / h;
    double& a = p.alpha[i];
    if (s_.av_switch == GasSwitch::MorrisMonaghan) {
      const double src = std::max(-div, 0.0);  // d alpha/dt = -(a - min)/tau + src (max - a)
      a = (a + dt * (s_.alpha_min * inv_tau + src * s_.alpha)) / (1.0 + dt * (inv_tau + src));
    } else {
      const double ddiv = last_dt_ > 0 ? (div - p.div_v[i]) / last_dt_ : 0.0;
      const double A = std::max(-ddiv, 0.0);
      const double H2A = p.h[i] * p.h[i] * A;
      const double loc = std::max(s_.alpha * H2A / (c * c + H2A), s_.alpha_min);
      a = a < loc ? loc : loc + (a - loc) * std::exp(-dt * inv_tau);
    }
    a = std::clamp(a, s_.alpha_min, s_.alpha);
  }

  GasSetup<D> s_;
  ScaledKernel<D> W_;
  double last_dt_ = 0.0;  ///< the step before this one (Cullen & Dehnen's d(div v)/dt)
};

/// Momentum and internal energy of the gas (see the file's head), and the time-step limit
/// dt_i = cfl * 2 h_i / max_j v_sig,ij with v_sig,ij = c_i + c_j + beta max(-w_ij, 0)
/// (Monaghan 1997; at rest cfl h / c), and cfl sqrt(h_i / |a_i|), MIN over particles and ranks.
///
/// Two passes. The stepper integrates with symplectic Euler (v_n+1 = v_n + dt a_n, x_n+1 =
/// x_n + dt v_n+1, u_n+1 = u_n + dt du_n). The energy equation is evaluated with the
/// time-centred velocities v + dt a / 2 (pass 2, after the accelerations of pass 1 are sent to
/// the ghosts): the kinetic energy a kick adds is exactly m dt a . (v + dt a / 2), so the total
/// energy sum m (v^2/2 + u) is conserved to round-off by every step (measured: 5e-14 on the
/// Sedov blast; with du from v_n, the textbook pairing, -10.6 % there at cfl 0.25, first order
/// in dt). Measured trade-off: u then lags the drift's density change by half a kick, and where
/// the viscosity switch lets alpha fall to 0 round-off acoustic noise in a uniform state grows
/// (Sod, 3600 particles: error 7e-4 in the undisturbed left state with a floor of 0); with du
/// from v_n it grew eightfold per 0.01 time units, with v_n+1 not at all but energy is lost at
/// first order. Hence the switches' floor alpha_min = 0.1 by default.
template <int D>
class GasForces : public Phase<D> {
 public:
  explicit GasForces(const GasSetup<D>& s) : s_(s), W_(s.kernel) {}
  std::string name() const override { return "gas-momentum+energy"; }
  FieldSet reads() const override {
    return {Field::Density,   Field::Pressure, Field::Energy,
            Field::Smoothing, Field::Omega,    Field::AvAlpha};
  }
  FieldSet fields() const override {
    return {Field::Density,      Field::Pressure,  Field::Energy, Field::EnergyRate,
            Field::Acceleration, Field::Smoothing, Field::Omega,  Field::AvAlpha};
  }
  bool wall_neighbours() const override { return false; }
  bool cached_w() const override { return false; }
  bool cached_g() const override { return false; }

  void run(StepContext<D>& ctx) override {
    auto& p = ctx.particles;
    double dt_min = std::numeric_limits<double>::infinity();
    auto pos = [&](std::uint32_t j) -> const Vec<D>& { return p.x[j]; };
    auto vel = [&](std::uint32_t j) -> const Vec<D>& { return p.v[j]; };
    const double reach = ctx.kernel.support();  // images out to the largest pair support
    // Pass 1: accelerations (pressure and viscosity) and the signal velocities.
    for (std::size_t i = 0; i < p.n_local; ++i) {
      if (p.kind[i] != Kind::Fluid) continue;
      const Particle self = particle(p, i);
      Vec<D> acc = Vec<D>::Zero();
      double vsig_max = 2.0 * self.c;
      for_each_gas_pair(
          p, ctx.neighbours, s_.mirrors, i, reach, pos, vel,
          [&](std::uint32_t j, const Vec<D>& y, const Vec<D>& vj, const Vec<D>&) {
            const Pair pr = pair(p, self, j, y, vj);
            if (!pr.valid) return;
            acc -= (p.m[j] * (pr.Pi * self.A * pr.Fi + pr.Pj * pr.Aj * pr.Fj) / pr.r) * pr.xij;
            vsig_max = std::max(vsig_max, self.c + pr.cj + s_.beta * std::max(-pr.w, 0.0));
          });
      p.a[i] += acc;
      const double h = self.H / s_.kfac;
      dt_min = std::min(dt_min, s_.cfl * 2.0 * h / vsig_max);
      const double a = p.a[i].norm();
      if (a > 0) dt_min = std::min(dt_min, s_.cfl * std::sqrt(h / a));
    }
    MPI_Allreduce(MPI_IN_PLACE, &dt_min, 1, MPI_DOUBLE, MPI_MIN, ctx.comm);
    dt_limit_ = dt_min;
    if (!ctx.step_follows) return;  // the final evaluation: no step, no energy rate
    // Pass 2: the energy equation with the end-of-step velocities v + dt a.
    ctx.refresh_ghosts({Field::Acceleration});
    const double dt = ctx.dt;
    for (std::size_t i = 0; i < p.n_local; ++i) {
      if (p.kind[i] != Kind::Fluid) continue;
      const Particle self = particle(p, i);
      const Vec<D> vi_end = p.v[i] + 0.5 * dt * p.a[i];
      double du = 0.0;
      for_each_gas_pair(
          p, ctx.neighbours, s_.mirrors, i, reach, pos, vel,
          [&](std::uint32_t j, const Vec<D>& y, const Vec<D>& vj, const Vec<D>& flip) {
            const Pair pr = pair(p, self, j, y, vj);
            if (!pr.valid) return;
            // An image's time-centred velocity: the image of v + dt a / 2.
            const Vec<D> vj_end = vj + 0.5 * dt * flip.cwiseProduct(p.a[j]);
            const double w_end = (vi_end - vj_end).dot(pr.xij) / pr.r;
            du += p.m[j] * pr.Pi * self.A * pr.Fi * w_end;
            // Price (2008): driven by the pressure jump (zero in pressure equilibrium, so a
            // contact discontinuity keeps its density jump); F <= 0: heat flows to the colder.
            if (s_.conductivity > 0.0) {
              const double rho_bar = 0.5 * (self.rho + p.rho[j]);
              const double vu = std::sqrt(std::abs(self.P - p.p[j]) / rho_bar);
              du += p.m[j] * s_.conductivity * vu * (p.u[i] - p.u[j]) * 0.5 *
                    (pr.Fi / (p.omega[i] * self.rho) + pr.Fj / (p.omega[j] * p.rho[j]));
            }
          });
      p.du[i] += du;
    }
  }

  double time_step_limit() const override { return dt_limit_; }
  std::map<std::string, double> saved_state() const override {
    return {{"dt_limit", std::isfinite(dt_limit_) ? dt_limit_ : -1.0}};
  }
  void restore_state(const std::map<std::string, double>& s) override {
    if (auto it = s.find("dt_limit"); it != s.end())
      dt_limit_ = it->second > 0 ? it->second : std::numeric_limits<double>::infinity();
  }

 private:
  struct Particle {
    std::size_t i;
    double H, rho, P, c, A;  ///< A = 1 / (Omega rho^2)
  };
  struct Pair {
    bool valid = false;
    Vec<D> xij;
    double r = 0, Fi = 0, Fj = 0, w = 0, cj = 0, Aj = 0;
    double Pi = 0, Pj = 0;  ///< pressures plus Phantom's q of each side
  };
  Particle particle(const Particles<D>& p, std::size_t i) const {
    return {i,
            p.h[i],
            p.rho[i],
            p.p[i],
            sound_speed(p.p[i], p.rho[i]),
            1.0 / (p.omega[i] * p.rho[i] * p.rho[i])};
  }
  Pair pair(const Particles<D>& p, const Particle& s, std::uint32_t j, const Vec<D>& y,
            const Vec<D>& vj) const {
    Pair q;
    q.xij = p.x[s.i] - y;
    q.r = q.xij.norm();
    const double Hj = p.h[j];
    if (q.r <= 0.0 || (q.r >= s.H && q.r >= Hj)) return q;
    q.valid = true;
    q.Fi = q.r < s.H ? W_.dWdr(q.r, s.H) : 0.0;
    q.Fj = q.r < Hj ? W_.dWdr(q.r, Hj) : 0.0;
    const Vec<D> vij = p.v[s.i] - vj;
    q.w = vij.dot(q.xij) / q.r;
    q.cj = sound_speed(p.p[j], p.rho[j]);
    q.Aj = 1.0 / (p.omega[j] * p.rho[j] * p.rho[j]);
    q.Pi = s.P;
    q.Pj = p.p[j];
    if (q.w < 0.0) {  // Phantom's q for approaching pairs
      double qi = -0.5 * s.rho * (p.alpha[s.i] * s.c - s_.beta * q.w) * q.w;
      double qj = -0.5 * p.rho[j] * (p.alpha[j] * q.cj - s_.beta * q.w) * q.w;
      if (s_.damped) {
        const double chi = hybrid::chi(vij.norm(), std::max(s.H, Hj), s.rho, p.rho[j], q.r);
        qi *= chi;
        qj *= chi;
      }
      q.Pi += qi;
      q.Pj += qj;
    }
    return q;
  }
  double sound_speed(double pressure, double rho) const {
    return std::sqrt(s_.gamma * std::max(pressure, 0.0) / rho);
  }

  GasSetup<D> s_;
  ScaledKernel<D> W_;
  double dt_limit_ = std::numeric_limits<double>::infinity();
};

}  // namespace hybridsph
