// The compressible gas method's parameters (method: {type: gas, ...}).
#pragma once

#include "methods/method.hpp"

namespace hybridsph {

enum class GasFlavour { Classical, Hybrid };  ///< which reading of the gas equations

struct GasParams : MethodParams {
  GasFlavour flavour = GasFlavour::Classical;
  double gamma = 1.4;
  double av_alpha = 1.0;  ///< Monaghan artificial viscosity
  double av_beta = 2.0;
  bool av_switch = false;     ///< Morris & Monaghan 1997 switch (not implemented: refused)
  double conductivity = 1.0;  ///< artificial conductivity coefficient (0: off)
  std::vector<std::pair<std::string, ParamValue>> entries() const override {
    return {{"flavour", std::string(flavour == GasFlavour::Hybrid ? "hybrid" : "classical")},
            {"gamma", gamma},
            {"av_alpha", av_alpha},
            {"av_beta", av_beta},
            {"av_switch", av_switch},
            {"conductivity", conductivity}};
  }
};

}  // namespace hybridsph
