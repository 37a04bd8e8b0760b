// The snapshot columns, listed once (as SWIFT's hydro_io.h does): each output field's name (the
// dataset name and the word a case lists under output.fields), its components in the file,
// the particle array it copies, and the groups it is written for. The case schema takes the
// names a case may list from here (output_field_names()), the stepper gathers its snapshot
// groups from here (snapshot_groups()).
#pragma once

#include "hybridsph/io/snapshot.hpp"
#include "hybridsph/particles.hpp"
#include "hybridsph/vec.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hybridsph {

struct OutputField {
  std::string_view name;
  int components;              ///< in the file: 1, or 3 for vectors (zero-padded below 3D)
  std::optional<Field> field;  ///< the particle array; none: the mass (a core array, no Field)
  bool fluid;                  ///< written for the fluid group
  bool wall;                   ///< written for the wall group
  bool always;                 ///< written whatever output.fields says (position)
};

/// In the order a case lists them in messages; position first (always written). A column
/// whose field the run's phases do not allocate is not written, even when listed (clamped
/// without the hybrid method).
inline constexpr std::array<OutputField, 11> kSnapshotFields{{
    {"position", 3, Field::Position, true, true, true},
    {"velocity", 3, Field::Velocity, true, false, false},
    {"density", 1, Field::Density, true, false, false},
    {"pressure", 1, Field::Pressure, true, false, false},
    {"mass", 1, std::nullopt, true, true, false},
    {"acceleration", 3, Field::Acceleration, true, false, false},
    {"internal_energy", 1, Field::Energy, true, false, false},
    {"clamped", 1, Field::Clamped, true, false, false},
    {"neighbours", 1, Field::Neighbours, true, false, false},
    {"support_radius", 1, Field::Smoothing, true, false, false},
    {"av_alpha", 1, Field::AvAlpha, true, false, false},
}};

constexpr bool components_match_storage() {
  for (const auto& f : kSnapshotFields)
    if (f.components != (f.field && is_vector_field(*f.field) ? 3 : 1)) return false;
  return true;
}
static_assert(components_match_storage(), "a vector field must have 3 components, a scalar 1");

/// The names a case may list under output.fields, in table order (position, always written,
/// is not among them).
std::vector<std::string> output_field_names();

/// The snapshot groups of this rank's local particles: "fluid" (`n_fluid` particles over all
/// ranks) and, when `n_wall` is set, "wall"; each with the table's columns that `wanted`
/// lists (or that are always written) and that `p` holds.
template <int D>
std::vector<SnapshotGroup> snapshot_groups(const Particles<D>& p,
                                           const std::vector<std::string>& wanted,
                                           std::int64_t n_fluid,
                                           std::optional<std::int64_t> n_wall) {
  std::vector<SnapshotGroup> groups;
  groups.push_back({"fluid", n_fluid, {}, {}});
  if (n_wall) groups.push_back({"wall", *n_wall, {}, {}});
  // Each column resolved once to the array it copies: a vector or a scalar one.
  struct Column {
    const std::vector<Vec<D>>* vec = nullptr;
    const std::vector<double>* scalar = nullptr;
  };
  for (auto& g : groups) {
    const Kind kind = g.name == "fluid" ? Kind::Fluid : Kind::Wall;
    std::vector<Column> columns;
    for (const auto& f : kSnapshotFields) {
      if (!(kind == Kind::Fluid ? f.fluid : f.wall)) continue;
      if (!f.always && std::find(wanted.begin(), wanted.end(), f.name) == wanted.end()) continue;
      if (f.field && !p.has(*f.field)) continue;
      g.fields.push_back({std::string(f.name), f.components, {}});
      if (!f.field)
        columns.push_back({nullptr, &p.m});
      else if (f.components == 3)
        columns.push_back({&p.vec(*f.field), nullptr});
      else
        columns.push_back({nullptr, &p.scalar(*f.field)});
    }
    // Exact sizes (push_back's doubling would leave up to half of each column as slack).
    const auto rows = static_cast<std::size_t>(
        std::count(p.kind.begin(), p.kind.begin() + static_cast<std::ptrdiff_t>(p.n_local), kind));
    g.id.reserve(rows);
    for (auto& field : g.fields) field.data.reserve(rows * static_cast<std::size_t>(field.ncomp));
    for (std::size_t i = 0; i < p.n_local; ++i) {
      if (p.kind[i] != kind) continue;
      g.id.push_back(p.id[i]);
      for (std::size_t c = 0; c < columns.size(); ++c) {
        auto& data = g.fields[c].data;
        if (columns[c].vec) {
          const auto v3 = to3<D>((*columns[c].vec)[i]);
          data.insert(data.end(), v3.begin(), v3.end());
        } else {
          data.push_back((*columns[c].scalar)[i]);
        }
      }
    }
  }
  return groups;
}

}  // namespace hybridsph
