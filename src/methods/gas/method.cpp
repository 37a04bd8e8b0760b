// Compressible SPH (adaptive smoothing lengths with grad-h terms, artificial viscosity with an
// optional switch, Price's conductivity, reflecting walls), and its hybrid flavour (density
// from the Newmark displacement, chi-damped AV). The equations: phases.hpp, docs/method.md.
#include "methods/gas/method.hpp"

#include "methods/gas/phases.hpp"
#include "methods/shared/effects.hpp"
#include "methods/shared/newmark.hpp"

#include <algorithm>
#include <cmath>

namespace hybridsph {
namespace {

/// Support radius over the classical smoothing length h of the kernel (kernel.hpp).
double support_over_h(KernelKind k) {
  return k == KernelKind::Quintic ? 3.0 : 2.0;
}

/// Each block's initial support radius C (m / rho)^(1/D) (C = kernel.support), from its mass
/// when the case gives it, else from its spacing.
template <class F>
void for_each_initial_support(const Case& c, F&& f) {
  for (const auto& block : c.fluid) {
    const double rho = block.density.value_or(c.material.rho0);
    const double spacing =
        block.mass ? std::pow(*block.mass / rho, 1.0 / c.dimension) : block.dx.value_or(c.dx);
    f(c.kernel.support * spacing);
  }
}

class Gas : public MethodOf<Gas> {
 public:
  const char* name() const override { return "gas"; }
  config::Names keys() const override {
    return {"flavour",      "gamma",   "smoothing", "h_max_factor", "av_alpha",
            "av_alpha_min", "av_beta", "av_switch", "conductivity", "chi"};
  }
  std::shared_ptr<const MethodParams> read(const config::Map& m) const override {
    using namespace config;
    auto p = std::make_shared<GasParams>();
    if (auto x = m.get("flavour"))
      p->flavour = x->choice(std::vector<std::pair<std::string, GasFlavour>>{
          {"classical", GasFlavour::Classical}, {"hybrid", GasFlavour::Hybrid}});
    read_number(m, "gamma", p->gamma, above(1));
    if (auto x = m.get("smoothing"))
      p->smoothing = x->choice(std::vector<std::pair<std::string, GasSmoothing>>{
          {"adaptive", GasSmoothing::Adaptive}, {"fixed", GasSmoothing::Fixed}});
    read_number(m, "h_max_factor", p->h_max_factor, at_least(1));
    read_number(m, "av_alpha", p->av_alpha, at_least(0));
    read_number(m, "av_alpha_min", p->av_alpha_min, at_least(0));
    read_number(m, "av_beta", p->av_beta, at_least(0));
    if (auto x = m.get("av_switch")) {
      // YAML booleans are accepted: false = none, true = Morris & Monaghan (1997).
      const std::string t = x->text("one of none, morris_monaghan, cullen_dehnen");
      if (t == "false" || t == "no" || t == "off")
        p->av_switch = GasAvSwitch::None;
      else if (t == "true" || t == "yes" || t == "on")
        p->av_switch = GasAvSwitch::MorrisMonaghan;
      else
        p->av_switch = x->choice(std::vector<std::pair<std::string, GasAvSwitch>>{
            {"none", GasAvSwitch::None},
            {"morris_monaghan", GasAvSwitch::MorrisMonaghan},
            {"cullen_dehnen", GasAvSwitch::CullenDehnen}});
    }
    if (p->av_switch != GasAvSwitch::None && p->av_alpha_min > p->av_alpha)
      m.get("av_alpha_min")->fail("above av_alpha (the switch's ceiling)", "<= av_alpha");
    read_number(m, "conductivity", p->conductivity, at_least(0));
    read_flag(m, "chi", p->chi);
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
    if (p.smoothing == GasSmoothing::Adaptive) {
      // The neighbour lists, cells and halos are sized for the largest support a particle
      // may take, h_max_factor times the largest initial one; the first step's CFL estimate
      // uses the smallest initial one (later steps: the phase's per-particle limit).
      double lo = 1e300, hi = 0.0;
      for_each_initial_support(c, [&](double H) {
        lo = std::min(lo, H);
        hi = std::max(hi, H);
      });
      r.support = p.h_max_factor * hi;
      r.smoothing = lo / support_over_h(c.kernel.kind);
    }
  }
  template <int D>
  PhaseList<D> build(const Case& c, const Resolved& r) const {
    const auto& g = c.method.get<GasParams>();
    const bool hybrid = g.flavour == GasFlavour::Hybrid;
    GasSetup<D> s;
    s.gamma = g.gamma;
    s.adaptive = g.smoothing == GasSmoothing::Adaptive;
    s.C = c.kernel.support;
    s.H_fixed = r.support;
    s.kfac = support_over_h(c.kernel.kind);
    s.alpha = g.av_alpha;
    s.alpha_min = g.av_alpha_min;
    s.beta = g.av_beta;
    s.conductivity = g.conductivity;
    s.av_switch = g.av_switch == GasAvSwitch::None             ? GasSwitch::None
                  : g.av_switch == GasAvSwitch::MorrisMonaghan ? GasSwitch::MorrisMonaghan
                                                               : GasSwitch::CullenDehnen;
    s.predicted = hybrid;
    s.damped = hybrid && g.chi;
    s.beta1 = hybrid::kDefaultBeta1;
    s.cfl = c.time.cfl;
    s.kernel = c.kernel.kind;
    // Walls: the walled faces of the domain box are mirrors (the scene's boundary particles
    // are not used by this method).
    for (int k = 0; k < D; ++k) {
      s.mirrors.wall[2 * k] = c.walls.sides[2 * k];
      s.mirrors.wall[2 * k + 1] = c.walls.sides[2 * k + 1];
      s.mirrors.lo[k] = c.domain.lo[k];
      s.mirrors.hi[k] = c.domain.hi[k];
    }
    PhaseList<D> phases;
    phases.push_back(std::make_unique<GasDensity<D>>(s));
    phases.push_back(std::make_unique<GasForces<D>>(s));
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
