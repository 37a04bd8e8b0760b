// The contract of a method's room (src/methods/<name>/). A room reads and checks its own
// parameters (method.* in the case file), supplies the defaults the scene needs (lattice,
// reference speed, sound speed) and builds the phases it runs. The registry
// (methods/registry.cpp) is the only list of rooms; nothing else names a method.
#pragma once

#include "config/reader.hpp"
#include "hybridsph/case.hpp"
#include "hybridsph/phase.hpp"
#include "hybridsph/scene.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace hybridsph {

/// One method parameter as a snapshot records it: a flag, an integer, a number or a word.
using ParamValue = std::variant<bool, std::int64_t, double, std::string>;

/// A method's parameters as read from `method:`; each room derives its own struct.
struct MethodParams {
  virtual ~MethodParams() = default;
  /// Every parameter as {key without "method.", value}, defaults included. Snapshots record
  /// them as attributes method.KEY (hybridsph/io/run_attributes.hpp); none unless listed.
  virtual std::vector<std::pair<std::string, ParamValue>> entries() const { return {}; }
};

template <int D>
using Dim = std::integral_constant<int, D>;

class MethodRoom {
 public:
  virtual ~MethodRoom() = default;
  /// The value of method.type that selects it.
  virtual const char* name() const = 0;
  /// The method.* keys it reads, besides type.
  virtual config::Names keys() const = 0;
  /// Reads its parameters from the method map, whose keys were checked against keys(). Errors
  /// and warnings go through the map's reader (file, line, key).
  virtual std::shared_ptr<const MethodParams> read(const config::Map& m) const = 0;
  /// The fluid lattice when resolution.lattice is not set.
  virtual LatticeKind default_lattice() const { return LatticeKind::Cubic; }
  /// The same when it depends on the room's parameters (the hybrid's reading); the default
  /// asks default_lattice().
  virtual LatticeKind default_lattice_for(const Case&) const { return default_lattice(); }
  /// Whether a fluid block's pressure must be positive (a gas: it sets the internal energy).
  virtual bool compressible() const { return false; }
  /// The density at which the method's equation of state gives pressure `p` (a fluid block's
  /// hydrostatic start, issue 10), for a method with one (weakly compressible); nullopt for a
  /// method that keeps the density at rho0 and solves for the pressure. `r` holds c0.
  virtual std::optional<double> rest_density(const Case&, const Resolved&, double) const {
    return std::nullopt;
  }
  /// Sets r.v_ref and r.c0 (the signal speed of the CFL step) from the scene's numbers.
  virtual void resolve(const Case& c, Resolved& r) const = 0;
  /// The phases of one run, each subscribed to its hook (phase.hpp). The effects the case names
  /// (viscosity, gravity) come from add_effect_phases() in methods/shared/effects.hpp.
  virtual PhaseList<1> phases(const Case& c, const Resolved& r, Dim<1>) const = 0;
  virtual PhaseList<2> phases(const Case& c, const Resolved& r, Dim<2>) const = 0;
  virtual PhaseList<3> phases(const Case& c, const Resolved& r, Dim<3>) const = 0;
};

/// A room whose phase builder is one template, `template <int D> PhaseList<D> build(const Case&,
/// const Resolved&) const` in Room.
template <class Room>
class MethodOf : public MethodRoom {
 public:
  PhaseList<1> phases(const Case& c, const Resolved& r, Dim<1>) const override {
    return static_cast<const Room*>(this)->template build<1>(c, r);
  }
  PhaseList<2> phases(const Case& c, const Resolved& r, Dim<2>) const override {
    return static_cast<const Room*>(this)->template build<2>(c, r);
  }
  PhaseList<3> phases(const Case& c, const Resolved& r, Dim<3>) const override {
    return static_cast<const Room*>(this)->template build<3>(c, r);
  }
};

/// Reads an optional number or flag of a method map into `out` (the common case of read()).
inline void read_number(const config::Map& m, const char* key, double& out,
                        const config::Range& range) {
  if (auto x = m.get(key)) out = x->number(range);
}
inline void read_flag(const config::Map& m, const char* key, bool& out) {
  if (auto x = m.get(key)) out = x->boolean();
}

/// The reference speed when the case sets none: the fastest initial block or free fall from
/// the fluid's height, whichever is larger.
inline double default_v_ref(const Resolved& r) {
  return std::max(r.initial_speed, r.free_fall_speed);
}

}  // namespace hybridsph
