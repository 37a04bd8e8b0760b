#include "hybridsph/io/run_attributes.hpp"

#include "hybridsph/kernel.hpp"
#include "methods/method.hpp"

#include <cstdint>
#include <string>
#include <variant>

namespace hybridsph {

namespace {

/// A method parameter as an attribute: flags as the texts true / false.
SnapshotAttribute::Value attribute_value(const ParamValue& value) {
  if (const bool* flag = std::get_if<bool>(&value)) return std::string(*flag ? "true" : "false");
  if (const auto* integer = std::get_if<std::int64_t>(&value)) return *integer;
  if (const double* number = std::get_if<double>(&value)) return *number;
  return std::get<std::string>(value);
}

}  // namespace

std::vector<SnapshotAttribute> run_attributes(const Case& c, const Resolved& r) {
  std::vector<SnapshotAttribute> out{
      {"case", c.name},
      {"method", c.method.type},
      {"kernel", std::string(to_string(c.kernel.kind))},
      {"dx", c.dx},
      {"support", r.support},
      {"smoothing", r.smoothing},
      {"c0", r.c0},
      {"v_ref", r.v_ref},
      {"dt", r.dt},
      {"dt_mode", std::string(r.cfl ? "cfl" : "fixed")},
      {"rho0", c.material.rho0},
      {"n_fluid", std::int64_t{r.n_fluid}},
      {"n_wall", std::int64_t{r.n_wall}},
      {"version", std::string(HYBRIDSPH_VERSION)},
  };
  if (c.method.params)
    for (const auto& [key, value] : c.method.params->entries())
      out.push_back({"method." + key, attribute_value(value)});
  return out;
}

}  // namespace hybridsph
