// The paper's hybrid SPH / pressure-potential method: the pair-potential pressure, the two-pass
// clamp with heat, the Newmark displacement density; the case's viscosity (the damped one is
// the paper's) and gravity.
#include "methods/hybrid/method.hpp"

#include "methods/hybrid/phases.hpp"
#include "methods/shared/effects.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace hybridsph {
namespace {

class Hybrid : public MethodOf<Hybrid> {
 public:
  const char* name() const override { return "hybrid"; }
  config::Names keys() const override {
    return {"eps", "zeta", "alpha", "eta", "beta1", "c0", "v_ref", "clamp"};
  }
  std::shared_ptr<const MethodParams> read(const config::Map& m) const override {
    using namespace config;
    auto p = std::make_shared<HybridParams>();
    read_number(m, "eps", p->eps, above(0));
    read_number(m, "zeta", p->zeta, above(0));
    read_number(m, "alpha", p->alpha, kAnyReal);
    read_number(m, "eta", p->eta, between(0, true, 1, true));
    read_number(m, "beta1", p->beta1, between(0, false, 6, false));
    read_number(m, "c0", p->c0, at_least(0));
    read_number(m, "v_ref", p->v_ref, at_least(0));
    read_flag(m, "clamp", p->clamp);
    // Outside the paper's stable ranges: allowed, but worth a warning.
    auto stable = [&](const char* key, double x, const Range& r) {
      if (auto e = m.get(key); e && !r.contains(x))
        e->warn(number_text(x) + " lies outside the paper's stable range",
                std::string("recommended ") + key + " " + r.bounds());
    };
    stable("eps", p->eps, at_least(0.3));
    stable("zeta", p->zeta, between(0.5, false, 2.0, false));
    stable("alpha", p->alpha, between(0.8, false, 2.25, false));
    return p;
  }
  /// The potential's stable packing (docs/method.md, point 1).
  LatticeKind default_lattice() const override { return LatticeKind::ClosePacked; }
  void resolve(const Case& c, Resolved& r) const override {
    const auto& p = c.method.get<HybridParams>();
    r.v_ref = p.v_ref > 0 ? p.v_ref : default_v_ref(r);
    // The compressibility rate sets the stiffness.
    r.c0 = p.c0 > 0 ? p.c0 : r.v_ref / std::sqrt(p.eta);
  }
  template <int D>
  PhaseList<D> build(const Case& c, const Resolved& r) const {
    const auto& hp = c.method.get<HybridParams>();
    std::shared_ptr<const HybridModel> model;
    try {
      model = std::make_shared<const HybridModel>(D, c.kernel.support, c.dx, c.material.rho0, r.c0,
                                                  hp, fluid_lattice(c));
    } catch (const std::invalid_argument& e) {
      // The calibration names the parameter first: "eta: ...".
      const std::string what = e.what();
      const auto colon = what.find(':');
      const std::string key =
          colon == std::string::npos ? "method" : "method." + what.substr(0, colon);
      throw c.error(key, what.substr(colon == std::string::npos ? 0 : colon + 2),
                    "parameters whose rest lattice calibrates (docs/method.md, section 2)");
    }
    PhaseList<D> phases;
    phases.push_back(std::make_unique<PotentialPressure<D>>(model));
    const Vec<D> g = c.effects.gravity ? from3<D>(*c.effects.gravity) : Vec<D>::Zero();
    if (hp.clamp)
      phases.push_back(std::make_unique<IncompressibilityClamp<D>>(model, r.n_fluid, g));
    phases.push_back(std::make_unique<DisplacementDensity<D>>(hp.beta1));
    add_effect_phases<D>(c, r, phases);
    return phases;
  }
};

}  // namespace

const MethodRoom& hybrid_method() {
  static const Hybrid room;
  return room;
}

}  // namespace hybridsph
