#include "hybridsph/scene.hpp"

#include "hybridsph/kernel.hpp"
#include "methods/method.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace hybridsph {

namespace {

/// A lattice of number density 1 / dx^D as a conventional cell (edges `cell`) with a basis
/// (fractions of the cell), and its nearest-neighbour distance.
struct LatticeCell {
  Real3 cell{1, 1, 1};
  std::vector<Real3> basis;
  double nearest = 1.0;
};

LatticeCell lattice_cell(int dim, LatticeKind kind, double dx) {
  LatticeCell L;
  if (kind == LatticeKind::Cubic || dim == 1) {
    L.cell = {dx, dx, dx};
    L.basis = {{0, 0, 0}};
    L.nearest = dx;
  } else if (dim == 2) {  // hexagonal: area sqrt(3)/2 a^2 per particle
    const double a = dx * std::sqrt(2.0 / std::sqrt(3.0));
    L.cell = {a, std::sqrt(3.0) * a, dx};
    L.basis = {{0, 0, 0}, {0.5, 0.5, 0}};
    L.nearest = a;
  } else {  // FCC: 4 particles per cubic cell of edge 4^(1/3) dx
    const double c = std::cbrt(4.0) * dx;
    L.cell = {c, c, c};
    L.basis = {{0, 0, 0}, {0, 0.5, 0.5}, {0.5, 0, 0.5}, {0.5, 0.5, 0}};
    L.nearest = c / std::sqrt(2.0);
  }
  return L;
}

/// Calls fn(point) for the sites of the lattice that fill the box [lo, hi]: the first site
/// sits `nearest - dx/2` inside each face, so that it is one nearest distance away from a
/// boundary particle dx/2 outside the face (for the cubic lattice: the cell centres).
template <class F>
void for_each_lattice(int dim, LatticeKind kind, const Real3& lo, const Real3& hi, double dx,
                      F&& fn) {
  const LatticeCell L = lattice_cell(dim, kind, dx);
  const double inset = L.nearest - 0.5 * dx;
  std::array<std::int64_t, 3> n{1, 1, 1};  // 64-bit: a fine 1D tube exceeds 2^31 sites
  for (int k = 0; k < dim; ++k)
    n[k] = std::max<std::int64_t>(
        0, static_cast<std::int64_t>(std::ceil((hi[k] - lo[k]) / L.cell[k])) + 1);
  const double tol = 1e-9 * dx;
  Real3 x{0, 0, 0};
  for (std::int64_t c = 0; c < n[2]; ++c)
    for (std::int64_t b = 0; b < n[1]; ++b)
      for (std::int64_t a = 0; a < n[0]; ++a)
        for (const Real3& site : L.basis) {
          const std::array<std::int64_t, 3> idx{a, b, c};
          bool inside = true;
          for (int k = 0; k < dim; ++k) {
            x[k] = lo[k] + inset + (static_cast<double>(idx[k]) + site[k]) * L.cell[k];
            inside = inside && x[k] <= hi[k] - inset + tol;
          }
          if (inside) fn(x);
        }
}

/// Offsets (in units of dx) of the lattice sites within `radius` of a site, itself included.
std::vector<Real3> lattice_offsets(int dim, LatticeKind kind, double radius) {
  const LatticeCell L = lattice_cell(dim, kind, 1.0);
  std::vector<Real3> out;
  const int n =
      static_cast<int>(std::ceil(radius / std::min({L.cell[0], L.cell[1], L.cell[2]}))) + 1;
  for (int c = (dim > 2 ? -n : 0); c <= (dim > 2 ? n : 0); ++c)
    for (int b = (dim > 1 ? -n : 0); b <= (dim > 1 ? n : 0); ++b)
      for (int a = -n; a <= n; ++a)
        for (const Real3& site : L.basis) {
          const std::array<int, 3> idx{a, b, c};
          Real3 x{0, 0, 0};
          double r2 = 0.0;
          for (int k = 0; k < dim; ++k) {
            x[k] = (idx[k] + site[k]) * L.cell[k];
            r2 += x[k] * x[k];
          }
          if (r2 < radius * radius) out.push_back(x);
        }
  return out;
}

double gravity_norm(const Case& c) {
  if (!c.effects.gravity) return 0.0;
  double g2 = 0.0;
  for (double g : *c.effects.gravity) g2 += g * g;
  return std::sqrt(g2);
}

/// Extent of the fluid along the gravity direction (or 0 without gravity).
double fluid_height(const Case& c) {
  const double g = gravity_norm(c);
  if (g == 0.0) return 0.0;
  double lo = 1e300, hi = -1e300;
  for (const auto& block : c.fluid) {
    for (int corner = 0; corner < (1 << c.dimension); ++corner) {
      double s = 0.0;
      for (int k = 0; k < c.dimension; ++k) {
        const double xk = (corner >> k) & 1 ? block.box.hi[k] : block.box.lo[k];
        s -= xk * (*c.effects.gravity)[k] / g;  // height above an origin, along -g
      }
      lo = std::min(lo, s);
      hi = std::max(hi, s);
    }
  }
  return hi - lo;
}

template <int D>
double lattice_kernel_sum(LatticeKind lattice, KernelKind kind, double support_over_dx) {
  const SmoothingKernel<D> W(kind, support_over_dx);  // in units of dx
  double sum = 0.0;
  for (const Real3& x : lattice_offsets(D, lattice, support_over_dx))
    sum += W.W(std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]));
  return sum;
}

}  // namespace

LatticeKind fluid_lattice(const Case& c) {
  if (c.lattice) return *c.lattice;
  return c.method.room->default_lattice_for(c);
}

double lattice_kernel_sum(int dim, LatticeKind lattice, KernelKind kind, double support_over_dx) {
  switch (dim) {
    case 1:
      return lattice_kernel_sum<1>(lattice, kind, support_over_dx);
    case 2:
      return lattice_kernel_sum<2>(lattice, kind, support_over_dx);
    default:
      return lattice_kernel_sum<3>(lattice, kind, support_over_dx);
  }
}

double lattice_neighbours(int dim, LatticeKind lattice, double support_over_dx) {
  return static_cast<double>(lattice_offsets(dim, lattice, support_over_dx).size() - 1);
}

void generate_scene(const Case& c, const std::function<void(const SeedParticle&)>& emit) {
  const int dim = c.dimension;
  // The summation density of the rest lattice is rho * dx^D * sum W, which differs from rho by
  // up to a few per cent: masses are set so that the interior of a block at rest has exactly
  // its density (unless the case gives the mass).
  const LatticeKind lattice = fluid_lattice(c);
  auto lattice_mass = [&](double rho, double dx) {
    const double support_over_dx = c.kernel.support * c.dx / dx;
    return rho * std::pow(dx, dim) /
           lattice_kernel_sum(dim, lattice, c.kernel.kind, support_over_dx);
  };
  std::int64_t id = 0;
  for (const auto& block : c.fluid) {
    const double dx = block.dx.value_or(c.dx);
    const double rho = block.density.value_or(c.material.rho0);
    const double mass = block.mass.value_or(lattice_mass(rho, dx));
    for_each_lattice(dim, lattice, block.box.lo, block.box.hi, dx, [&](const Real3& x) {
      emit(SeedParticle{x, block.velocity, mass, rho, block.pressure.value_or(0.0), id++,
                        Kind::Fluid});
    });
  }
  if (!c.walls.any()) return;
  // Boundary particles: the fluid's lattice continued over the box grown by `layers` (rounded
  // up to whole lattice cells, so that a block filling the box from its low corner continues
  // into the wall without a seam) on each walled side, minus the box itself. A wall as thick as
  // the support is a piece of rest lattice and gets the lattice mass; thinner walls get Akinci
  // et al. (2012)'s volume-weighted mass at start-up. For the hybrid method the wall is then
  // frozen fluid: a particle next to it sees the bulk's neighbourhood (docs/method.md).
  const LatticeCell cell = lattice_cell(dim, lattice, c.dx);
  Real3 lo = c.domain.lo, hi = c.domain.hi;
  for (int k = 0; k < dim; ++k) {
    const double thick = std::ceil(wall_layers(c) * c.dx / cell.cell[k] - 1e-9) * cell.cell[k];
    if (c.walls.sides[2 * k]) lo[k] -= thick;
    if (c.walls.sides[2 * k + 1]) hi[k] += thick;
  }
  const double wall_mass = lattice_mass(c.material.rho0, c.dx);
  std::int64_t wid = 0;
  for_each_lattice(dim, lattice, lo, hi, c.dx, [&](const Real3& x) {
    bool inside = true;
    for (int k = 0; k < dim; ++k) inside = inside && x[k] > c.domain.lo[k] && x[k] < c.domain.hi[k];
    if (inside) return;
    emit(SeedParticle{x, {0, 0, 0}, wall_mass, c.material.rho0, 0.0, wid++, Kind::Wall});
  });
}

namespace {
int full_support_layers(const Case& c) {
  return std::max(1, static_cast<int>(std::ceil(c.kernel.support - 0.5 - 1e-9)));
}
}  // namespace

int wall_layers(const Case& c) {
  return c.walls.layers > 0 ? c.walls.layers : full_support_layers(c);
}

bool walls_cover_support(const Case& c) {
  return wall_layers(c) >= full_support_layers(c);
}

Resolved resolve(const Case& c) {
  Resolved r;
  generate_scene(c, [&](const SeedParticle& s) {
    if (s.kind == Kind::Fluid) {
      ++r.n_fluid;
      r.fluid_mass += s.mass;
    } else {
      ++r.n_wall;
    }
  });
  r.support = c.kernel.support * c.dx;
  r.smoothing = r.support / (c.kernel.kind == KernelKind::Quintic ? 3.0 : 2.0);
  r.expected_neighbours = lattice_neighbours(c.dimension, fluid_lattice(c), c.kernel.support);
  r.fluid_height = fluid_height(c);

  double v0 = 0.0;
  for (const auto& block : c.fluid) {
    double v2 = 0.0;
    for (double vk : block.velocity) v2 += vk * vk;
    v0 = std::max(v0, std::sqrt(v2));
  }
  r.initial_speed = v0;
  r.free_fall_speed = std::sqrt(2.0 * gravity_norm(c) * r.fluid_height);
  c.method.room->resolve(c, r);  // v_ref and c0: the method's defaults
  if (r.speed_bound == 0.0) r.speed_bound = 2.0 * std::max(r.c0, 10.0 * r.v_ref);
  r.cfl = !c.time.dt.has_value();
  r.cfl_dt = std::min(r.c0 + v0 > 0 ? c.time.cfl * r.smoothing / (r.c0 + v0) : r.dt_max, r.dt_max);
  if (!std::isfinite(r.cfl_dt)) r.cfl_dt = 0.0;
  r.dt = r.cfl ? r.cfl_dt : *c.time.dt;
  return r;
}

double estimate_particles(const Case& c) {
  const int dim = c.dimension;
  double n = 0.0;
  for (const auto& block : c.fluid) {
    double count = 1.0;
    for (int k = 0; k < dim; ++k)
      count *= (block.box.hi[k] - block.box.lo[k]) / block.dx.value_or(c.dx);
    n += count;
  }
  if (c.walls.any()) {  // the shell of walls around the domain box
    double inner = 1.0, outer = 1.0;
    for (int k = 0; k < dim; ++k) {
      const double length = c.domain.hi[k] - c.domain.lo[k];
      const double grow = c.walls.layers * c.dx * (c.walls.sides[2 * k] + c.walls.sides[2 * k + 1]);
      inner *= length / c.dx;
      outer *= (length + grow) / c.dx;
    }
    n += outer - inner;
  }
  return n;
}

std::vector<std::string> resolved_warnings(const Case& c, const Resolved& r) {
  std::vector<std::string> out;
  if (!r.cfl && r.cfl_dt > 0 && r.dt > r.cfl_dt) {
    char buf[300];
    std::snprintf(buf, sizeof buf,
                  "%.4g s is %.3g times the CFL step of the fluid at rest (%.4g s: time.cfl %.3g, "
                  "c0 %.4g m/s)",
                  r.dt, r.dt / r.cfl_dt, r.cfl_dt, c.time.cfl, r.c0);
    out.push_back(c.warning("time.dt", buf,
                            "the run may diverge (the watchdog stops it); leave time.dt unset "
                            "for the CFL step"));
  }
  return out;
}

}  // namespace hybridsph
