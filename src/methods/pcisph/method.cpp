// PCISPH (Solenthaler & Pajarola 2009): a predictor-corrector pressure solve to a density-error
// target, after the case's viscosity and gravity.
#include "methods/pcisph/method.hpp"

#include "methods/pcisph/phases.hpp"
#include "methods/shared/effects.hpp"
#include "methods/wcsph/method.hpp"

#include <string>

namespace hybridsph {
namespace {

class Pcisph : public MethodOf<Pcisph> {
 public:
  const char* name() const override { return "pcisph"; }
  config::Names keys() const override {
    return {"density_error", "min_iterations", "max_iterations", "c0", "v_ref"};
  }
  std::shared_ptr<const MethodParams> read(const config::Map& m) const override {
    auto p = std::make_shared<PcisphParams>();
    read_number(m, "density_error", p->density_error, config::between(0, true, 1, true));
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
    read_number(m, "c0", p->c0, config::at_least(0));
    read_number(m, "v_ref", p->v_ref, config::at_least(0));
    return p;
  }
  void resolve(const Case& c, Resolved& r) const override {
    const auto& p = c.method.get<PcisphParams>();
    r.v_ref = p.v_ref > 0 ? p.v_ref : default_v_ref(r);
    r.c0 = mach_tenth_c0(p.c0, r.v_ref);
  }
  template <int D>
  PhaseList<D> build(const Case& c, const Resolved& r) const {
    const auto& p = c.method.get<PcisphParams>();
    PcisphSettings s;
    s.rho0 = c.material.rho0;
    s.density_error = p.density_error;
    s.min_iterations = p.min_iterations;
    s.max_iterations = p.max_iterations;
    s.mass = r.fluid_mass / static_cast<double>(r.n_fluid);  // the prototype's mass
    s.dx = c.dx;
    if (c.effects.gravity) s.gravity = *c.effects.gravity;
    PhaseList<D> phases;
    phases.push_back(
        std::make_unique<PcisphPressure<D>>(s, SmoothingKernel<D>(c.kernel.kind, r.support)));
    add_wall_repulsion<D>(c, r, phases);  // hook force: the solve sees it (docs/method.md, "Walls")
    add_effect_phases<D>(c, r, phases);
    return phases;
  }
};

}  // namespace

const MethodRoom& pcisph_method() {
  static const Pcisph room;
  return room;
}

}  // namespace hybridsph
