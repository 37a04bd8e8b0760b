#include "hybridsph/io/fields.hpp"

namespace hybridsph {

std::vector<std::string> output_field_names() {
  std::vector<std::string> names;
  for (const auto& f : kSnapshotFields)
    if (!f.always) names.emplace_back(f.name);
  return names;
}

}  // namespace hybridsph
