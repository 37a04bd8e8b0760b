// The hybrid method's parameters (method: {type: hybrid, ...}) and the calibration they ask for.
#pragma once

#include "methods/hybrid/potential.hpp"
#include "methods/method.hpp"
#include "methods/shared/newmark.hpp"

namespace hybridsph {

/// method.reading: which reading of the paper's liquid model (docs/method.md, "Liquid
/// readings"). Paper: the pair potential carries the pressure (an elastic solid, measured);
/// Eos: an equation of state on the displacement density (16)/(19) carries it, the potential
/// is kept as short-range core and cohesion; Projection: the clamp grown into a density
/// constraint on the displacement density, solved by iterated projection.
enum class HybridReading { Paper, Eos, Projection };
const char* to_string(HybridReading r);

struct HybridParams : MethodParams {
  double eps = 0.6;                            ///< asymptotic factor (paper eq. 10)
  double zeta = 1.25;                          ///< depth factor
  double alpha = 1.0;                          ///< dispersion coefficient
  double eta = 0.01;                           ///< compressibility rate
  double beta1 = hybrid::kDefaultBeta1;        ///< Newmark interpolation parameter (eq. 19)
  double c0 = 0.0;                             ///< 0: c0 = v_ref / sqrt(eta)
  double v_ref = 0.0;                          ///< 0: sqrt(2 g H)
  bool clamp = true;                           ///< Algorithm 1 on/off
  HybridReading reading = HybridReading::Eos;  ///< docs/method.md, "Liquid readings"
  /// eos: contact distance of the potential's core (its zero-force distance), in dx.
  double core = 0.7;
  /// eos, projection: surface tension [N/m] the potential's cohesive branch is scaled to
  /// (water at 20 C: 0.0728 N/m).
  double surface_tension = 0.0728;
  std::int64_t max_iterations = 50;  ///< projection: most projection passes per step
  std::vector<std::pair<std::string, ParamValue>> entries() const override {
    return {{"eps", eps},
            {"zeta", zeta},
            {"alpha", alpha},
            {"eta", eta},
            {"beta1", beta1},
            {"c0", c0},
            {"v_ref", v_ref},
            {"clamp", clamp},
            {"reading", std::string(to_string(reading))},
            {"core", core},
            {"surface_tension", surface_tension},
            {"max_iterations", max_iterations}};
  }
};

namespace hybrid {

/// calibrate() from the user's hybrid parameters (eps, zeta, alpha, eta).
inline Calibration calibrate(int dim, double support_over_dx, const HybridParams& params,
                             Lattice lattice = kDefaultLattice) {
  return calibrate(dim, support_over_dx, params.eps, params.zeta, params.alpha, params.eta,
                   lattice);
}

}  // namespace hybrid

}  // namespace hybridsph
