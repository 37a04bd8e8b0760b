// WCSPH (Becker & Teschner 2007): summation density, Tait equation of state, symmetric pressure
// force; the case's viscosity and gravity.
#include "methods/wcsph/method.hpp"

#include "methods/shared/boundary.hpp"
#include "methods/shared/effects.hpp"
#include "methods/wcsph/phases.hpp"

#include <cmath>

namespace hybridsph {
namespace {

class Wcsph : public MethodOf<Wcsph> {
 public:
  const char* name() const override { return "wcsph"; }
  config::Names keys() const override {
    return {"c0", "gamma", "v_ref", "clamp_negative_pressure"};
  }
  std::shared_ptr<const MethodParams> read(const config::Map& m) const override {
    auto p = std::make_shared<WcsphParams>();
    read_number(m, "c0", p->c0, config::at_least(0));
    read_number(m, "gamma", p->gamma, config::at_least(1));
    read_number(m, "v_ref", p->v_ref, config::at_least(0));
    read_flag(m, "clamp_negative_pressure", p->clamp_negative_pressure);
    return p;
  }
  void resolve(const Case& c, Resolved& r) const override {
    const auto& p = c.method.get<WcsphParams>();
    r.v_ref = p.v_ref > 0 ? p.v_ref : default_v_ref(r);
    r.c0 = mach_tenth_c0(p.c0, r.v_ref);
  }
  /// Tait's equation inverted: rho = rho0 (1 + p / B)^(1 / gamma), B = rho0 c0^2 / gamma.
  std::optional<double> rest_density(const Case& c, const Resolved& r, double p) const override {
    const auto& w = c.method.get<WcsphParams>();
    const double B = c.material.rho0 * r.c0 * r.c0 / w.gamma;
    return c.material.rho0 * std::pow(1.0 + p / B, 1.0 / w.gamma);
  }
  template <int D>
  PhaseList<D> build(const Case& c, const Resolved& r) const {
    const auto& p = c.method.get<WcsphParams>();
    PhaseList<D> phases;
    const double B = c.material.rho0 * r.c0 * r.c0 / p.gamma;
    phases.push_back(std::make_unique<TaitPressure<D>>(
        TaitEos{c.material.rho0, B, p.gamma, p.clamp_negative_pressure}));
    phases.push_back(std::make_unique<SymmetricPressureForce<D>>());
    add_wall_repulsion<D>(c, r, phases);  // docs/method.md, "Walls"
    add_effect_phases<D>(c, r, phases);
    return phases;
  }
};

}  // namespace

const MethodRoom& wcsph_method() {
  static const Wcsph room;
  return room;
}

}  // namespace hybridsph
