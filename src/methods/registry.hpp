// The one list of methods. Adding a method is its room (src/methods/<name>/) and one line in
// registry.cpp; nothing else in the code names a method.
#pragma once

#include "methods/method.hpp"

#include <string>
#include <vector>

namespace hybridsph {

/// Every method, in the order messages list them.
const std::vector<const MethodRoom*>& methods();

/// The method named `type`, or nullptr.
const MethodRoom* find_method(const std::string& type);

/// The method names, in registry order.
config::Names method_names();

/// The phase list of a case's method and effects, ordered by hook (stable within a hook).
template <int D>
PhaseList<D> build_phases(const Case& c, const Resolved& r);

}  // namespace hybridsph
