#include "methods/registry.hpp"

#include <algorithm>

namespace hybridsph {

// Each room defines its accessor in its own method.cpp.
const MethodRoom& wcsph_method();
const MethodRoom& pcisph_method();
const MethodRoom& dfsph_method();
const MethodRoom& hybrid_method();
const MethodRoom& gas_method();

const std::vector<const MethodRoom*>& methods() {
  static const std::vector<const MethodRoom*> all{
      &wcsph_method(), &pcisph_method(), &dfsph_method(), &hybrid_method(), &gas_method(),
  };
  return all;
}

const MethodRoom* find_method(const std::string& type) {
  for (const MethodRoom* m : methods())
    if (type == m->name()) return m;
  return nullptr;
}

config::Names method_names() {
  config::Names names;
  for (const MethodRoom* m : methods()) names.emplace_back(m->name());
  return names;
}

template <int D>
PhaseList<D> build_phases(const Case& c, const Resolved& r) {
  PhaseList<D> phases = c.method.room->phases(c, r, Dim<D>{});
  std::stable_sort(phases.begin(), phases.end(),
                   [](const auto& a, const auto& b) { return a->hook() < b->hook(); });
  return phases;
}

template PhaseList<1> build_phases<1>(const Case&, const Resolved&);
template PhaseList<2> build_phases<2>(const Case&, const Resolved&);
template PhaseList<3> build_phases<3>(const Case&, const Resolved&);

}  // namespace hybridsph
