// The compressible gas method's parameters (method: {type: gas, ...}).
#pragma once

#include "methods/method.hpp"

namespace hybridsph {

enum class GasFlavour { Classical, Hybrid };  ///< which reading of the gas equations
enum class GasSmoothing { Adaptive, Fixed };  ///< rho h^D = const per particle, or one h
enum class GasAvSwitch { None, MorrisMonaghan, CullenDehnen };

struct GasParams : MethodParams {
  GasFlavour flavour = GasFlavour::Classical;
  double gamma = 1.4;
  GasSmoothing smoothing = GasSmoothing::Adaptive;
  /// Adaptive h: the largest support radius, in units of the largest initial one (the
  /// neighbour lists' radius and cell size are sized for it).
  double h_max_factor = 2.0;
  double av_alpha = 1.0;      ///< alpha (no switch) or alpha_max (switch)
  double av_alpha_min = 0.1;  ///< the switch's floor
  double av_beta = 2.0;       ///< v_sig = alpha c + beta |w|
  GasAvSwitch av_switch = GasAvSwitch::None;
  double conductivity = 1.0;  ///< artificial conductivity coefficient alpha_u (0: off)
  bool chi = true;            ///< flavour hybrid: the viscosity times chi_ij of eq. (21)
  std::vector<std::pair<std::string, ParamValue>> entries() const override {
    const char* sw = av_switch == GasAvSwitch::None             ? "none"
                     : av_switch == GasAvSwitch::MorrisMonaghan ? "morris_monaghan"
                                                                : "cullen_dehnen";
    return {{"flavour", std::string(flavour == GasFlavour::Hybrid ? "hybrid" : "classical")},
            {"gamma", gamma},
            {"smoothing", std::string(smoothing == GasSmoothing::Adaptive ? "adaptive" : "fixed")},
            {"h_max_factor", h_max_factor},
            {"av_alpha", av_alpha},
            {"av_alpha_min", av_alpha_min},
            {"av_beta", av_beta},
            {"av_switch", std::string(sw)},
            {"conductivity", conductivity},
            {"chi", chi}};
  }
};

}  // namespace hybridsph
