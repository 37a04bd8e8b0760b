// The viscosity models every liquid method may name (effects.viscosity): Monaghan's artificial
// viscosity, Morris et al. (1997)'s laminar viscosity and the paper's damped viscosity
// (20)-(21). They share one pair loop (add_viscous_accelerations).
#pragma once

#include "hybridsph/phase.hpp"
#include "methods/shared/newmark.hpp"

#include <algorithm>
#include <cmath>

namespace hybridsph {

/// min(x, 0), bitwise, without a branch: x - |x| is 2x (exact) for x < 0 and 0 otherwise. GCC
/// 12 compiles std::min(x, 0.0) to a compare and a jump unless signed zeros and NaN may be
/// ignored (-ffast-math); in the viscosity's pair loop that jump went either way on about every
/// other pair (approaching or receding): the artificial viscosity's phase took 22 % less time
/// without it on the 3D dam break (2026-12-17, issue 8).
inline double negative_part(double x) {
  return 0.5 * (x - std::abs(x));
}

/// One fluid-neighbour pair as the viscous terms see it: a wall is at rest and takes the fluid
/// particle's density (no-slip friction).
template <int D>
struct ViscousPair {
  std::uint32_t j;  ///< the neighbour
  std::size_t k;    ///< the pair's index in the neighbour list (cached kernel values)
  Vec<D> rij;       ///< x_i - x_j
  Vec<D> vij;       ///< v_i - v_j (v_i for a wall)
  double rho_i, rho_j;
  double m_j;
};

/// a_i += sum_j term(pair) over its neighbours, for every local fluid particle: the loop all
/// viscosity models share.
template <int D, class Term>
void add_viscous_accelerations(StepContext<D>& ctx, Term&& term) {
  auto& p = ctx.particles;
  const auto& nl = ctx.neighbours;
  for (std::size_t i = 0; i < p.n_local; ++i) {
    if (p.kind[i] != Kind::Fluid) continue;
    Vec<D> acc = Vec<D>::Zero();
    nl.for_each(i, [&](std::uint32_t j, std::size_t k) {
      const bool wall = p.kind[j] != Kind::Fluid;
      const ViscousPair<D> pair{j,
                                k,
                                p.x[i] - p.x[j],
                                wall ? p.v[i] : Vec<D>(p.v[i] - p.v[j]),
                                p.rho[i],
                                wall ? p.rho[i] : p.rho[j],
                                p.m[j]};
      acc += term(pair);
    });
    p.a[i] += acc;
  }
}

/// Monaghan's artificial viscosity (as in Becker & Teschner 2007): for approaching pairs
/// Pi_ij = -nu (v_ij . x_ij) / (|x_ij|^2 + 0.01 h^2), nu = 2 alpha h c0 / (rho_i + rho_j).
template <int D>
class ArtificialViscosity : public Phase<D> {
 public:
  ArtificialViscosity(double alpha, double h, double c0) : alpha_(alpha), h_(h), c0_(c0) {}
  std::string name() const override { return "viscosity(artificial)"; }
  bool wall_neighbours() const override { return false; }
  bool cached_w() const override { return false; }
  FieldSet reads() const override { return {Field::Density}; }
  FieldSet fields() const override { return {Field::Density, Field::Acceleration}; }
  void run(StepContext<D>& ctx) override {
    const double eps2 = 0.01 * h_ * h_;
    const auto& nl = ctx.neighbours;
    const double nu0 = 2.0 * alpha_ * h_ * c0_;
    // min(v_ij . x_ij, 0) switches receding pairs off; one division per pair.
    add_viscous_accelerations(ctx, [&](const ViscousPair<D>& q) -> Vec<D> {
      const double vr = negative_part(q.vij.dot(q.rij));
      const double Pi = -nu0 * vr / ((q.rho_i + q.rho_j) * (q.rij.squaredNorm() + eps2));
      return -(q.m_j * Pi * nl.g(q.k)) * q.rij;
    });
  }

 private:
  double alpha_, h_, c0_;
};

/// Laminar viscosity with Morris et al. (1997)'s gradient-based Laplacian:
/// a_i += sum_j m_j 2 nu (x_ij . grad W_ij) / (rho_j (|x_ij|^2 + 0.01 h^2)) v_ij, for
/// kinematic viscosity nu (rho_i ~ rho_j).
template <int D>
class LaminarViscosity : public Phase<D> {
 public:
  LaminarViscosity(double nu, double h) : nu_(nu), h_(h) {}
  std::string name() const override { return "viscosity(laminar)"; }
  bool wall_neighbours() const override { return false; }
  bool cached_w() const override { return false; }
  FieldSet reads() const override { return {Field::Density}; }
  FieldSet fields() const override { return {Field::Density, Field::Acceleration}; }
  void run(StepContext<D>& ctx) override {
    const double eps2 = 0.01 * h_ * h_;
    const auto& nl = ctx.neighbours;
    add_viscous_accelerations(ctx, [&](const ViscousPair<D>& q) -> Vec<D> {
      const double r2 = q.rij.squaredNorm();
      const double f = nl.g(q.k) * r2 / (q.rho_j * (r2 + eps2));  // x_ij . grad W / (...)
      return (2.0 * nu_ * q.m_j * f) * q.vij;
    });
  }

 private:
  double nu_, h_;
};

/// (20)-(21) read on the velocity difference (docs/method.md, open point 8): Morris et al.
/// (1997)'s gradient-based Laplacian, a_i += sum_j m_j 2 nu (x_ij . grad W_ij) /
/// (rho_j (|x_ij|^2 + 0.01 h^2)) v_ij chi_ij, chi the damping factor (21). nu is the material
/// viscosity plus the artificial one, alpha h c0 / (2 (D + 2)) (Monaghan 2005's equivalence).
/// Uniform translation gives no force; pair terms are antisymmetric.
template <int D>
class DampedViscosity : public Phase<D> {
 public:
  /// nu [m^2/s], h the smoothing length (regularisation), H the support radius (the paper's
  /// h in chi).
  DampedViscosity(double nu, double h, double H) : nu_(nu), h_(h), H_(H) {}
  std::string name() const override { return "viscosity(damped)"; }
  bool wall_neighbours() const override { return false; }
  bool cached_w() const override { return false; }
  bool cached_g() const override { return false; }  // positions may have moved (clamp)
  FieldSet reads() const override { return {Field::Density}; }
  FieldSet fields() const override { return {Field::Density, Field::Acceleration}; }
  void run(StepContext<D>& ctx) override {
    const auto& W = ctx.kernel;
    const double eps2 = 0.01 * h_ * h_;
    add_viscous_accelerations(ctx, [&](const ViscousPair<D>& q) -> Vec<D> {
      // Positions may have moved (clamp) since the list cached its kernel values.
      const double r = q.rij.norm();
      if (r <= 0.0) return Vec<D>::Zero();
      const double damping = hybrid::chi(q.vij.norm(), H_, q.rho_i, q.rho_j, r);
      const double f = W.dWdr(r) * r / (q.rho_j * (r * r + eps2));  // x_ij . grad W / (...)
      return (2.0 * nu_ * q.m_j * f * damping) * q.vij;
    });
  }

 private:
  double nu_, h_, H_;
};

}  // namespace hybridsph
