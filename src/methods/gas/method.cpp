// Classical compressible SPH (energy equation, Monaghan artificial viscosity, Price's
// conductivity), and its hybrid flavour (density from the Newmark displacement, chi-damped AV).
#include "methods/gas/method.hpp"

#include "methods/gas/phases.hpp"
#include "methods/shared/effects.hpp"
#include "methods/shared/newmark.hpp"

#include <algorithm>
#include <cmath>

namespace hybridsph {
namespace {

class Gas : public MethodOf<Gas> {
 public:
  const char* name() const override { return "gas"; }
  config::Names keys() const override {
    return {"flavour", "gamma", "av_alpha", "av_beta", "av_switch", "conductivity"};
  }
  std::shared_ptr<const MethodParams> read(const config::Map& m) const override {
    using namespace config;
    auto p = std::make_shared<GasParams>();
    if (auto x = m.get("flavour"))
      p->flavour = x->choice(std::vector<std::pair<std::string, GasFlavour>>{
          {"classical", GasFlavour::Classical}, {"hybrid", GasFlavour::Hybrid}});
    read_number(m, "gamma", p->gamma, above(1));
    read_number(m, "av_alpha", p->av_alpha, at_least(0));
    read_number(m, "av_beta", p->av_beta, at_least(0));
    read_flag(m, "av_switch", p->av_switch);
    read_number(m, "conductivity", p->conductivity, at_least(0));
    return p;
  }
  bool compressible() const override { return true; }
  void resolve(const Case& c, Resolved& r) const override {
    const auto& p = c.method.get<GasParams>();
    r.v_ref = default_v_ref(r);
    double cmax = 0.0;  // largest initial sound speed sqrt(gamma p / rho)
    for (const auto& block : c.fluid) {
      const double rho = block.density.value_or(c.material.rho0);
      cmax = std::max(cmax, std::sqrt(p.gamma * block.pressure.value_or(0.0) / rho));
    }
    r.c0 = cmax;
    // A gas expanding into vacuum reaches its escape speed 2 c / (gamma - 1) (Toro 2009,
    // section 4.3.3): twice that plus the sound speed and the fastest block bound the run.
    r.speed_bound = 2.0 * (cmax * (1.0 + 2.0 / (p.gamma - 1.0)) + r.initial_speed);
  }
  template <int D>
  PhaseList<D> build(const Case& c, const Resolved& r) const {
    const auto& g = c.method.get<GasParams>();
    if (g.av_switch)
      throw c.error("method.av_switch",
                    "the Morris & Monaghan (1997) switch is not implemented yet", "false");
    if (c.walls.any())  // GasForces has no boundary treatment: gas would leak through walls
      throw c.error("walls", "boundary particles with method gas are not implemented yet",
                    "no walls (pad the domain instead)");
    const bool hybrid = g.flavour == GasFlavour::Hybrid;
    PhaseList<D> phases;
    phases.push_back(std::make_unique<GasDensity<D>>(g.gamma, hybrid, hybrid::kDefaultBeta1));
    phases.push_back(std::make_unique<GasForces<D>>(GasForceParams{
        g.gamma, g.av_alpha, g.av_beta, g.conductivity, r.smoothing, r.support, hybrid}));
    add_effect_phases<D>(c, r, phases);
    return phases;
  }
};

}  // namespace

const MethodRoom& gas_method() {
  static const Gas room;
  return room;
}

}  // namespace hybridsph
