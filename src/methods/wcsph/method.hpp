// WCSPH's parameters (method: {type: wcsph, ...}).
#pragma once

#include "methods/method.hpp"

namespace hybridsph {

struct WcsphParams : MethodParams {
  double c0 = 0.0;     ///< speed of sound; 0: c0 = 10 * v_ref (v_ref below)
  double gamma = 7.0;  ///< Tait exponent
  double v_ref = 0.0;  ///< reference speed; 0: sqrt(2 g H) from gravity and fluid height
  bool clamp_negative_pressure = true;
  std::vector<std::pair<std::string, ParamValue>> entries() const override {
    return {{"c0", c0},
            {"gamma", gamma},
            {"v_ref", v_ref},
            {"clamp_negative_pressure", clamp_negative_pressure}};
  }
};

/// c0 when the case sets none: Mach 0.1 at the reference speed, density variations ~1 %
/// (Monaghan 1994). WCSPH and PCISPH's CFL step both use it.
inline double mach_tenth_c0(double c0_set, double v_ref) {
  return c0_set > 0 ? c0_set : 10.0 * v_ref;
}

}  // namespace hybridsph
