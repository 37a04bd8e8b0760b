// DFSPH (Bender & Koschier 2015, 2017): a divergence-free solve on the velocities before the
// forces and a constant-density solve after them (src/methods/dfsph/phases.hpp).
#include "methods/dfsph/method.hpp"

#include "methods/dfsph/phases.hpp"
#include "methods/shared/boundary.hpp"
#include "methods/shared/effects.hpp"

#include <cmath>
#include <limits>
#include <string>

namespace hybridsph {
namespace {

class Dfsph : public MethodOf<Dfsph> {
 public:
  const char* name() const override { return "dfsph"; }
  config::Names keys() const override {
    return {"density_error", "divergence_error", "min_iterations", "max_iterations",
            "v_ref",         "dt_max",           "relaxation",     "warm_start",
            "wall_force",    "wall_step",        "wall_approach",  "cfl"};
  }
  std::shared_ptr<const MethodParams> read(const config::Map& m) const override {
    auto p = std::make_shared<DfsphParams>();
    read_number(m, "density_error", p->density_error, config::between(0, true, 1, true));
    read_number(m, "divergence_error", p->divergence_error, config::between(0, true, 1, true));
    if (auto x = m.get("min_iterations"))
      p->min_iterations = static_cast<int>(x->integer(1, 1000000, "an integer >= 1"));
    if (auto x = m.get("max_iterations"))
      p->max_iterations = static_cast<int>(
          x->integer(p->min_iterations, 1000000,
                     "an integer >= min_iterations (" + std::to_string(p->min_iterations) + ")"));
    else if (p->max_iterations < p->min_iterations)
      m.get("min_iterations")
          ->fail("min_iterations = " + std::to_string(p->min_iterations) +
                     " exceeds the default max_iterations = " + std::to_string(p->max_iterations),
                 "min_iterations <= max_iterations (set max_iterations too)");
    read_number(m, "v_ref", p->v_ref, config::at_least(0));
    read_number(m, "dt_max", p->dt_max, config::at_least(0));
    read_number(m, "relaxation", p->relaxation, config::between(0, true, 1, false));
    read_number(m, "warm_start", p->warm_start, config::between(0, false, 1, false));
    read_flag(m, "wall_force", p->wall_force);
    read_number(m, "wall_step", p->wall_step, config::between(0, true, 1, false));
    read_number(m, "wall_approach", p->wall_approach, config::between(0, false, 1, false));
    read_number(m, "cfl", p->cfl, config::between(0, false, 1, false));
    return p;
  }
  /// Incompressible: no sound speed (c0 = 0), so the CFL step follows the particle speed alone,
  /// bounded by dt_max: the step at the reference speed, cfl h / v_ref (a fluid at rest would
  /// otherwise take any step).
  void resolve(const Case& c, Resolved& r) const override {
    const auto& p = c.method.get<DfsphParams>();
    r.v_ref = p.v_ref > 0 ? p.v_ref : default_v_ref(r);
    r.c0 = 0.0;
    if (p.dt_max > 0)
      r.dt_max = p.dt_max;
    else if (r.v_ref > 0)
      r.dt_max = (p.cfl > 0 ? p.cfl : c.time.cfl) * r.smoothing / r.v_ref;
    else if (!c.time.dt)
      throw c.error("method.v_ref",
                    "no reference speed can be derived (no gravity, no initial velocity)",
                    "method.v_ref > 0, method.dt_max > 0 or time.dt");
  }
  template <int D>
  PhaseList<D> build(const Case& c, const Resolved& r) const {
    const auto& p = c.method.get<DfsphParams>();
    DfsphSettings s;
    s.rho0 = c.material.rho0;
    s.density_error = p.density_error;
    s.divergence_error = p.divergence_error;
    s.min_iterations = p.min_iterations;
    s.max_iterations = p.max_iterations;
    s.relaxation = p.relaxation;
    s.warm_start = p.warm_start;
    if (p.wall_force && wall_repulsion_on(c)) {  // WallRepulsion's r0 and D
      s.wall_range = wall_repulsion_range(c);
      s.wall_strength = wall_repulsion_strength(c, r);
    }
    s.wall_step = p.wall_step;
    s.wall_approach = p.wall_approach;
    s.cfl = p.cfl > 0 ? p.cfl : c.time.cfl;
    s.smoothing = r.smoothing;
    // SPlisHSPlasH skips the divergence solve with fewer than 20 neighbours (3D), 3/4 of the 26
    // of its rest lattice at support 2 dx: the same fraction of this case's lattice.
    s.min_neighbours = static_cast<std::size_t>(std::ceil(0.75 * r.expected_neighbours));
    if (c.effects.gravity) s.gravity = *c.effects.gravity;
    auto solver = std::make_shared<DfsphSolver<D>>(s);
    PhaseList<D> phases;
    phases.push_back(std::make_unique<DfsphDivergencePhase<D>>(solver));  // hook pre-force
    phases.push_back(std::make_unique<DfsphDensityPhase<D>>(solver));     // hook pressure-solve
    // The viscosity's signal speed: no sound speed here, so the WCSPH value 10 v_ref, for
    // which alpha means the same dissipation as in the other liquid methods.
    Resolved effects = r;
    effects.c0 = 10.0 * r.v_ref;
    add_effect_phases<D>(c, effects, phases);
    // Monaghan's wall force (docs/method.md, "Walls"), hook force: v* includes it; its step
    // limit is the density phase's (DfsphSettings::wall_range).
    if (p.wall_force) add_wall_repulsion<D>(c, r, phases);
    return phases;
  }
};

}  // namespace

const MethodRoom& dfsph_method() {
  static const Dfsph room;
  return room;
}

}  // namespace hybridsph
