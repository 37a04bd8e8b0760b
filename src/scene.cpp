#include "hybridsph/scene.hpp"

#include "geometry/lattice.hpp"
#include "geometry/shapes.hpp"
#include "hybridsph/kernel.hpp"
#include "methods/method.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace hybridsph {

namespace {

using geometry::lattice_cell;
using geometry::LatticeCell;

/// Calls fn(point) for the sites of the lattice that fill the box [lo, hi]: the first site
/// sits `nearest - dx/2` inside each face, so that it is one nearest distance away from a
/// boundary particle dx/2 outside the face (for the cubic lattice: the cell centres). Used for
/// the side walls, whose grown box starts a whole number of cells before the domain: the same
/// sites as the scene's lattice anchored at the domain.
template <class F>
void for_each_lattice(int dim, LatticeKind kind, const Real3& lo, const Real3& hi, double dx,
                      F&& fn) {
  const LatticeCell L = lattice_cell(dim, kind, dx);
  const double inset = L.inset;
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

namespace {

/// The rest pressure of the hydrostatic blocks (issue 10): p = density |g| (surface - height),
/// heights along -g, the surface the highest point of the block's shape on the vertical line
/// through the particle (geometry::column_top: the top of its column, so a tilted surface
/// gives a tilted pressure field and an obstacle under water does not cut the column), or for
/// imported particles the highest particle plus dx/2. A method with an equation of state
/// (MethodRoom::rest_density) gets the density of that pressure, realised through the mass
/// (summation density of a lattice of slowly varying mass gives the local mass over volume).
struct Hydrostatic {
  const Case& c;
  Real3 up{0, 0, 0};
  double g = 0.0;
  std::optional<Resolved> numbers;  // c0 for the equation of state
  std::vector<double> file_top;     // per block: imported particles' surface height

  explicit Hydrostatic(const Case& cs) : c(cs) {
    if (!c.effects.gravity) return;
    for (int k = 0; k < c.dimension; ++k) g += (*c.effects.gravity)[k] * (*c.effects.gravity)[k];
    g = std::sqrt(g);
    if (g > 0)
      for (int k = 0; k < c.dimension; ++k) up[k] = -(*c.effects.gravity)[k] / g;
    file_top.assign(c.fluid.size(), 0.0);
    for (std::size_t b = 0; b < c.fluid.size(); ++b) {
      const auto& block = c.fluid[b];
      if (!block.particles) continue;
      double top = -1e300;
      for (const auto& x : block.particles->x) top = std::max(top, height(x));
      file_top[b] = top + 0.5 * block.dx.value_or(c.dx);
    }
  }
  bool any() const {
    if (!(g > 0)) return false;
    for (const auto& block : c.fluid)
      if (block.initial == InitialState::Hydrostatic) return true;
    return false;
  }
  double height(const Real3& x) const {
    double h = 0.0;
    for (int k = 0; k < c.dimension; ++k) h += x[k] * up[k];
    return h;
  }
  /// The rest pressure of block b at x (0 above its surface or off its columns).
  double pressure(std::size_t b, const Real3& x) const {
    const auto& block = c.fluid[b];
    const double rho = block.density.value_or(c.material.rho0);
    double top = 0.0;
    if (block.particles) {
      top = file_top[b];
    } else {
      const auto shape = block.shape ? block.shape : geometry::make_box(c.dimension, block.box);
      const double dx = block.dx.value_or(c.dx);
      const auto t = geometry::column_top(*shape, x, up, c.domain, dx);
      if (!t) return 0.0;
      top = *t;
    }
    return std::max(0.0, rho * g * (top - height(x)));
  }
  /// The density the method's equation of state gives for p, if the method has one.
  std::optional<double> density(double p) {
    if (!numbers) numbers = resolve_numbers(c);
    return c.method.room->rest_density(c, *numbers, p);
  }
  /// The rest pressure a boundary particle at x continues: that of the first hydrostatic block
  /// within a support radius of it, on the column through x moved into the block's box.
  std::optional<double> wall_pressure(const Real3& x) const {
    const double reach = c.kernel.support * c.dx * 1.5;
    for (std::size_t b = 0; b < c.fluid.size(); ++b) {
      const auto& block = c.fluid[b];
      if (block.initial != InitialState::Hydrostatic) continue;
      bool near = true;
      for (int k = 0; k < c.dimension; ++k)
        near = near && x[k] > block.box.lo[k] - reach && x[k] < block.box.hi[k] + reach;
      if (!near) continue;
      // Move x into the block's box (half a spacing inside its faces) across gravity only
      // (keeps its height).
      Real3 y = x;
      const double half = 0.5 * block.dx.value_or(c.dx);
      for (int k = 0; k < c.dimension; ++k)
        if (std::abs(up[k]) < 1e-12)
          y[k] = std::clamp(y[k], std::min(block.box.lo[k] + half, block.box.hi[k]),
                            std::max(block.box.hi[k] - half, block.box.lo[k]));
      return pressure(b, y);
    }
    return std::nullopt;
  }
};

}  // namespace

std::string describe(const ObstacleCut& cut) {
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "obstacles[%zu] took %lld of the %lld particles of fluid[%zu] (%.3g %%)",
                cut.obstacle, static_cast<long long>(cut.removed),
                static_cast<long long>(cut.sites), cut.block, 100.0 * cut.share());
  return buf;
}

void generate_scene(const Case& c, const std::function<void(const SeedParticle&)>& emit,
                    std::vector<ObstacleCut>* cuts) {
  const int dim = c.dimension;
  // taken[o][b]: the sites of block b that obstacle o took; sites[b]: block b's sites without
  // any obstacle.
  std::vector<std::vector<std::int64_t>> taken(c.obstacles.size(),
                                               std::vector<std::int64_t>(c.fluid.size(), 0));
  std::vector<std::int64_t> sites(c.fluid.size(), 0);
  // The summation density of the rest lattice is rho * dx^D * sum W, which differs from rho by
  // up to a few per cent: masses are set so that the interior of a block at rest has exactly
  // its density (unless the case gives the mass).
  const LatticeKind lattice = fluid_lattice(c);
  auto lattice_mass = [&](double rho, double dx) {
    const double support_over_dx = c.kernel.support * c.dx / dx;
    return rho * std::pow(dx, dim) /
           lattice_kernel_sum(dim, lattice, c.kernel.kind, support_over_dx);
  };
  Hydrostatic hydro(c);
  const bool hydrostatic = hydro.any();
  std::vector<geometry::ShapePtr> shapes;  // each block's shape (a box block: its box)
  for (const auto& block : c.fluid)
    shapes.push_back(block.particles ? nullptr
                     : block.shape   ? block.shape
                                     : geometry::make_box(dim, block.box));
  // Fluid: every block on the scene's lattice of its spacing, anchored at the domain's low
  // corner (one lattice per spacing), so that blocks meet without gaps or overlaps; a site
  // belongs to the first block holding it (touching blocks share their boundary's sites), keeps
  // the lattice's inset from the domain's faces and from every obstacle.
  std::int64_t id = 0;
  for (std::size_t b = 0; b < c.fluid.size(); ++b) {
    const auto& block = c.fluid[b];
    const double dx = block.dx.value_or(c.dx);
    const double rho = block.density.value_or(c.material.rho0);
    const double mass = block.mass.value_or(lattice_mass(rho, dx));
    const bool at_rest = hydrostatic && block.initial == InitialState::Hydrostatic;
    auto seed = [&](const Real3& x, const Real3& v) {
      if (!at_rest) {
        emit(SeedParticle{x, v, mass, rho, block.pressure.value_or(0.0), id++, Kind::Fluid});
        return;
      }
      const double p = hydro.pressure(b, x);
      const auto r = hydro.density(p);
      emit(SeedParticle{x, v, r ? lattice_mass(*r, dx) : mass, r.value_or(rho), p, id++,
                        Kind::Fluid});
    };
    if (block.particles) {  // imported: placed as read
      const auto& P = *block.particles;
      for (std::size_t i = 0; i < P.x.size(); ++i)
        seed(P.x[i], P.has_velocity ? P.v[i] : block.velocity);
      continue;
    }
    const LatticeCell L = lattice_cell(dim, lattice, dx);
    const double tol = 1e-9 * dx;
    Real3 origin = c.domain.lo;
    Box region = c.domain;
    for (int k = 0; k < dim; ++k) {
      origin[k] += L.inset;
      region.lo[k] += L.inset;
      region.hi[k] -= L.inset;
    }
    region = geometry::intersect(region, block.box, dim);
    const auto& shape = *shapes[b];
    geometry::for_each_site(dim, L, origin, region, tol, [&](const Real3& x) {
      if (shape.distance(x) > tol) return;
      for (std::size_t e = 0; e < b; ++e)  // claimed by an earlier block of this lattice
        if (shapes[e] && c.fluid[e].dx.value_or(c.dx) == dx && shapes[e]->distance(x) <= tol)
          return;
      ++sites[b];
      for (std::size_t o = 0; o < c.obstacles.size(); ++o)
        if (c.obstacles[o].shape->distance(x) < L.inset - tol) {
          ++taken[o][b];
          return;
        }
      seed(x, block.velocity);
    });
  }
  if (cuts)
    for (std::size_t o = 0; o < c.obstacles.size(); ++o)
      for (std::size_t b = 0; b < c.fluid.size(); ++b)
        if (taken[o][b] > 0) cuts->push_back(ObstacleCut{o, b, taken[o][b], sites[b]});
  if (!c.walls.any()) return;
  // Boundary particles: the fluid's lattice continued over the box grown by `layers` (rounded
  // up to whole lattice cells, so that a block filling the box from its low corner continues
  // into the wall without a seam) on each walled side, minus the box itself. A wall as thick as
  // the support is a piece of rest lattice and gets the lattice mass; thinner walls get Akinci
  // et al. (2012)'s volume-weighted mass at start-up. For the hybrid method the wall is then
  // frozen fluid: a particle next to it sees the bulk's neighbourhood (docs/method.md). Under a
  // hydrostatic block of a method with an equation of state the walls continue the block's
  // density (so that the fluid next to them sums its own).
  const LatticeCell cell = lattice_cell(dim, lattice, c.dx);
  const double wall_mass = lattice_mass(c.material.rho0, c.dx);
  std::int64_t wid = 0;
  auto wall = [&](const Real3& x) {
    if (hydrostatic)
      if (const auto p = hydro.wall_pressure(x))
        if (const auto r = hydro.density(*p)) {
          emit(SeedParticle{x, {0, 0, 0}, lattice_mass(*r, c.dx), *r, *p, wid++, Kind::Wall});
          return;
        }
    emit(SeedParticle{x, {0, 0, 0}, wall_mass, c.material.rho0, 0.0, wid++, Kind::Wall});
  };
  bool sides = false;
  for (bool side : c.walls.sides) sides = sides || side;
  if (sides) {
    Real3 lo = c.domain.lo, hi = c.domain.hi;
    for (int k = 0; k < dim; ++k) {
      const double thick = std::ceil(wall_layers(c) * c.dx / cell.cell[k] - 1e-9) * cell.cell[k];
      if (c.walls.sides[2 * k]) lo[k] -= thick;
      if (c.walls.sides[2 * k + 1]) hi[k] += thick;
    }
    for_each_lattice(dim, lattice, lo, hi, c.dx, [&](const Real3& x) {
      bool inside = true;
      for (int k = 0; k < dim; ++k)
        inside = inside && x[k] > c.domain.lo[k] && x[k] < c.domain.hi[k];
      if (inside) return;
      wall(x);
    });
  }
  // Obstacles: the scene's lattice inside each obstacle's shape, to the walls' depth
  // (wall_layers() spacings below its surface), inside the domain box; the same kind of
  // particle as the side walls', so every method's wall handling applies to them.
  const double depth = wall_layers(c) * c.dx;
  const double tol = 1e-9 * c.dx;
  Real3 origin = c.domain.lo;
  for (int k = 0; k < dim; ++k) origin[k] += cell.inset;
  for (std::size_t o = 0; o < c.obstacles.size(); ++o) {
    const auto& shape = *c.obstacles[o].shape;
    geometry::for_each_site(dim, cell, origin, c.obstacles[o].box, tol, [&](const Real3& x) {
      for (int k = 0; k < dim; ++k)
        if (!(x[k] > c.domain.lo[k] && x[k] < c.domain.hi[k])) return;  // a side wall's site
      const double d = shape.distance(x);
      if (d > tol || d < -depth) return;
      for (std::size_t e = 0; e < o; ++e)
        if (c.obstacles[e].shape->distance(x) <= tol) return;  // an earlier obstacle's
      wall(x);
    });
  }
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

Resolved resolve_numbers(const Case& c) {
  Resolved r;
  r.support = c.kernel.support * c.dx;
  r.smoothing = r.support / (c.kernel.kind == KernelKind::Quintic ? 3.0 : 2.0);
  r.expected_neighbours = lattice_neighbours(c.dimension, fluid_lattice(c), c.kernel.support);
  r.fluid_height = fluid_height(c);

  double v0 = 0.0;
  for (const auto& block : c.fluid) {
    double v2 = 0.0;
    for (double vk : block.velocity) v2 += vk * vk;
    if (block.particles && block.particles->has_velocity)
      for (const auto& v : block.particles->v) {
        double w2 = 0.0;
        for (double vk : v) w2 += vk * vk;
        v2 = std::max(v2, w2);
      }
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

Resolved resolve(const Case& c) {
  Resolved r = resolve_numbers(c);
  generate_scene(
      c,
      [&](const SeedParticle& s) {
        if (s.kind == Kind::Fluid) {
          ++r.n_fluid;
          r.fluid_mass += s.mass;
        } else {
          ++r.n_wall;
        }
      },
      &r.obstacle_cuts);
  return r;
}

double estimate_particles(const Case& c) {
  const int dim = c.dimension;
  double n = 0.0;
  for (const auto& block : c.fluid)  // the exact volume (or its quadrature) over dx^D
    n += block.particles ? static_cast<double>(block.particles->x.size())
                         : block.volume / std::pow(block.dx.value_or(c.dx), dim);
  bool sides = false;
  for (bool side : c.walls.sides) sides = sides || side;
  if (sides) {  // the shell of walls around the domain box
    double inner = 1.0, outer = 1.0;
    for (int k = 0; k < dim; ++k) {
      const double length = c.domain.hi[k] - c.domain.lo[k];
      const double grow = wall_layers(c) * c.dx * (c.walls.sides[2 * k] + c.walls.sides[2 * k + 1]);
      inner *= length / c.dx;
      outer *= (length + grow) / c.dx;
    }
    n += outer - inner;
  }
  for (const auto& o : c.obstacles)  // at most the obstacle's volume inside the domain
    n += o.volume / std::pow(c.dx, dim);
  return n;
}

MemoryEstimate estimate_memory(const Case& c, int ranks) {
  MemoryEstimate m;
  m.particles = estimate_particles(c);
  const double neighbours = lattice_neighbours(c.dimension, fluid_lattice(c), c.kernel.support);
  m.per_particle = kBytesPerParticle + kBytesPerNeighbour * std::max(0.0, neighbours - 32.0);
  // The grid's cells are at least a support radius wide; it spans the walls and a support
  // radius beyond them.
  const double edge = c.kernel.support * c.dx;
  const double margin = (c.walls.any() ? wall_layers(c) * c.dx : 0.0) + edge;
  m.cells = 1;
  for (int k = 0; k < c.dimension; ++k)
    m.cells *= std::max(1.0, std::ceil((c.domain.hi[k] - c.domain.lo[k] + 2 * margin) / edge));
  m.per_rank = m.particles * m.per_particle / ranks + m.cells * kBytesPerCell;
  return m;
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
  // An interval below the first step cannot be kept: a snapshot (checkpoint) every step.
  const std::pair<const char*, double> intervals[] = {
      {"output.interval", c.output.interval},
      {"output.checkpoint_interval", c.output.checkpoint_interval}};
  for (const auto& [key, interval] : intervals) {
    if (!(interval > 0 && interval < r.dt)) continue;
    char buf[200];
    std::snprintf(buf, sizeof buf, "%.4g s is shorter than the run's first step (%.4g s)", interval,
                  r.dt);
    out.push_back(c.warning(key, buf, "one is written every step, not every interval"));
  }
  return out;
}

}  // namespace hybridsph
