// The paper's hybrid SPH / pressure-potential method: the pair-potential pressure, the two-pass
// clamp with heat, the Newmark displacement density; the case's viscosity (the damped one is
// the paper's) and gravity.
#include "methods/hybrid/method.hpp"

#include "methods/hybrid/liquid.hpp"
#include "methods/hybrid/phases.hpp"
#include "methods/shared/effects.hpp"
#include "methods/wcsph/phases.hpp"

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

namespace hybridsph {
namespace {

class Hybrid : public MethodOf<Hybrid> {
 public:
  const char* name() const override { return "hybrid"; }
  config::Names keys() const override {
    return {"eps",   "zeta",  "alpha",   "eta",  "beta1",           "c0",
            "v_ref", "clamp", "reading", "core", "surface_tension", "max_iterations"};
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
    if (auto x = m.get("reading"))
      p->reading = x->choice(std::vector<std::pair<std::string, HybridReading>>{
          {"paper", HybridReading::Paper},
          {"eos", HybridReading::Eos},
          {"projection", HybridReading::Projection}});
    read_number(m, "core", p->core, between(0, true, 2, false));
    read_number(m, "surface_tension", p->surface_tension, at_least(0));
    if (auto x = m.get("max_iterations"))
      p->max_iterations = x->integer(1, 1000000, "an integer >= 1");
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
  /// The liquid readings (eos, projection) are SPH liquids and start on the cubic lattice like
  /// WCSPH (the close-packed one leaves holes at the side walls' seam, measured).
  LatticeKind default_lattice_for(const Case& c) const override {
    return c.method.get<HybridParams>().reading == HybridReading::Paper ? LatticeKind::ClosePacked
                                                                        : LatticeKind::Cubic;
  }
  void resolve(const Case& c, Resolved& r) const override {
    const auto& p = c.method.get<HybridParams>();
    r.v_ref = p.v_ref > 0 ? p.v_ref : default_v_ref(r);
    // The compressibility rate sets the stiffness.
    r.c0 = p.c0 > 0 ? p.c0 : r.v_ref / std::sqrt(p.eta);
  }
  /// The eos reading's equation of state inverted, rho = rho0 (1 + p / K), K = rho0 c0^2
  /// (EosDisplacementPressure): the one weakly compressible reading. The paper's reading (the
  /// pressure from the potential, no equation of state) and the projection (a density
  /// constraint at rho0) keep rho0 and take the hydrostatic pressure only.
  std::optional<double> rest_density(const Case& c, const Resolved& r, double p) const override {
    if (c.method.get<HybridParams>().reading != HybridReading::Eos) return std::nullopt;
    return c.material.rho0 * (1.0 + p / (c.material.rho0 * r.c0 * r.c0));
  }
  template <int D>
  PhaseList<D> build(const Case& c, const Resolved& r) const {
    const auto& hp = c.method.get<HybridParams>();
    std::shared_ptr<const HybridModel> model;
    try {
      model = std::make_shared<const HybridModel>(
          D, c.kernel.support, c.dx, c.material.rho0, r.c0, hp,
          // the liquid readings take the potential's
          // units from its stable close packing
          hp.reading == HybridReading::Paper ? fluid_lattice(c) : LatticeKind::ClosePacked);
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
    const Vec<D> g = c.effects.gravity ? from3<D>(*c.effects.gravity) : Vec<D>::Zero();
    switch (hp.reading) {
      case HybridReading::Paper:  // the paper as printed and read (docs/method.md, 1-8)
        phases.push_back(std::make_unique<PotentialPressure<D>>(model));
        if (hp.clamp) phases.push_back(std::make_unique<IncompressibilityClamp<D>>(model, g));
        phases.push_back(std::make_unique<DisplacementDensity<D>>(hp.beta1));
        break;
      case HybridReading::Eos: {  // docs/method.md, "Liquid readings": eos
        auto pairs = std::make_shared<const LiquidPairs>(
            *model, D, c.dx, hp.core, hp.surface_tension, hp.eta, true, hp.clamp);
        phases.push_back(std::make_unique<LiquidPairForce<D>>(pairs));
        if (hp.clamp) {
          // Algorithm 1 on the core's contact distance instead of the lattice spacing.
          auto core = std::make_shared<HybridModel>(*model);
          core->xi = pairs->xi;
          core->nearest = pairs->r_core;
          core->force_c = pairs->force_c;
          phases.push_back(std::make_unique<IncompressibilityClamp<D>>(
              std::shared_ptr<const HybridModel>(core), g));
        }
        phases.push_back(std::make_unique<EosDisplacementPressure<D>>(
            c.material.rho0, c.material.rho0 * r.c0 * r.c0, hp.beta1));
        phases.push_back(std::make_unique<SymmetricPressureForce<D>>());
        add_wall_repulsion<D>(c, r, phases);  // docs/method.md, "Walls"
        break;
      }
      case HybridReading::Projection: {  // docs/method.md, "Liquid readings": projection
        auto pairs = std::make_shared<const LiquidPairs>(*model, D, c.dx, hp.core,
                                                         hp.surface_tension, hp.eta, false, false);
        if (pairs->kappa > 0.0) phases.push_back(std::make_unique<LiquidPairForce<D>>(pairs));
        ProjectionSettings s;
        s.rho0 = c.material.rho0;
        s.eta = hp.eta;
        s.max_iterations = static_cast<int>(hp.max_iterations);
        if (c.effects.gravity) s.gravity = *c.effects.gravity;
        phases.push_back(std::make_unique<ProjectionPressure<D>>(s));  // hook: pressure solve
        add_wall_repulsion<D>(c, r, phases);  // hook force (docs/method.md, "Walls")
        break;
      }
    }
    add_effect_phases<D>(c, r, phases);
    return phases;
  }
};

}  // namespace

const char* to_string(HybridReading r) {
  switch (r) {
    case HybridReading::Paper:
      return "paper";
    case HybridReading::Eos:
      return "eos";
    case HybridReading::Projection:
      return "projection";
  }
  return "?";
}

const MethodRoom& hybrid_method() {
  static const Hybrid room;
  return room;
}

}  // namespace hybridsph
