// Checkpoint digests and value checks (checkpoint_check.hpp).
#include "checkpoint_check.hpp"

#include "collective.hpp"
#include "fnv.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <variant>

namespace hybridsph::io {
namespace {

/// splitmix64's finaliser: spreads a row's hash over all bits before rows are summed.
std::uint64_t mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// One row's digest: its id and its values. Rows are summed (mod 2^64), so the total does not
/// depend on their order or on the rank that holds them.
std::uint64_t row_digest(std::int64_t id, const double* values, int ncomp) {
  std::uint64_t h = fnv(&id, sizeof id);
  return mix(fnv(values, sizeof(double) * static_cast<std::size_t>(ncomp), h));
}

std::uint64_t summed(MPI_Comm comm, std::uint64_t local) {
  std::uint64_t total = 0;
  MPI_Allreduce(&local, &total, 1, MPI_UINT64_T, MPI_SUM, comm);
  return total;
}

std::uint64_t ids_digest(const std::vector<std::int64_t>& ids) {
  std::uint64_t sum = 0;
  for (const auto id : ids) sum += row_digest(id, nullptr, 0);
  return sum;
}

std::uint64_t field_digest(const std::vector<std::int64_t>& ids, const std::vector<double>& data,
                           int ncomp) {
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < ids.size(); ++i)
    sum += row_digest(ids[i], data.data() + i * static_cast<std::size_t>(ncomp), ncomp);
  return sum;
}

std::uint64_t attributes_digest(const std::map<std::string, SnapshotAttribute::Value>& all) {
  std::uint64_t h = kFnvOffset;
  for (const auto& name : kDigestedAttributes) {
    const std::string text = text_attribute(all, name);
    h = fnv(name.data(), name.size() + 1, h);  // with its terminator: names stay apart
    h = fnv(text.data(), text.size(), h);
    h = fnv("", 1, h);
  }
  return mix(h);
}

std::string hex(std::uint64_t x) {
  return fmt::format("{:016x}", x);
}

/// This rank's first problem with a group's values (empty: none): ids that are not its rows
/// (a checkpoint's rows are in id order), values not finite, masses and densities not
/// positive.
std::string value_problem(const CheckpointGroup& g) {
  const std::int64_t begin = g.first_row;
  for (std::size_t i = 0; i < g.id.size(); ++i)
    if (g.id[i] != begin + static_cast<std::int64_t>(i))
      return fmt::format("its {} ids are not 0..{} in order (row {} holds id {})", g.name,
                         g.global_count - 1, begin + static_cast<std::int64_t>(i), g.id[i]);
  for (std::size_t f = 0; f < g.names.size(); ++f) {
    const bool positive = g.names[f] == "mass" || g.names[f] == "density";
    for (std::size_t k = 0; k < g.fields[f].size(); ++k) {
      const double x = g.fields[f][k];
      const auto row = begin + static_cast<std::int64_t>(k / static_cast<std::size_t>(g.ncomp[f]));
      if (!std::isfinite(x))
        return fmt::format("its {} {} of id {} is {} (not finite)", g.name, g.names[f], row, x);
      if (positive && !(x > 0))
        return fmt::format("its {} {} of id {} is {} (not positive)", g.name, g.names[f], row, x);
    }
  }
  return {};
}

}  // namespace

std::string checkpoint_digests(MPI_Comm comm, const std::vector<SnapshotGroup>& groups,
                               const std::vector<SnapshotAttribute>& attributes) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& g : groups) {
    out[g.name + "/id"] = hex(summed(comm, ids_digest(g.id)));
    for (const auto& f : g.fields)
      out[g.name + "/" + f.name] = hex(summed(comm, field_digest(g.id, f.data, f.ncomp)));
  }
  std::map<std::string, SnapshotAttribute::Value> all;
  for (const auto& a : attributes) all[a.name] = a.value;
  out["attributes"] = hex(attributes_digest(all));
  return out.dump();
}

std::string checkpoint_damage(MPI_Comm comm, const CheckpointData& data) {
  const auto stored = data.attributes.find("checkpoint.digests");
  if (stored != data.attributes.end()) {
    nlohmann::json digests;
    if (const auto* text = std::get_if<std::string>(&stored->second))
      digests = nlohmann::json::parse(*text, nullptr, false);
    if (!digests.is_object()) return "its checksums are unreadable (the file is damaged)";
    auto differs = [&](const std::string& key, std::uint64_t value) {
      return !digests.contains(key) || !digests[key].is_string() ||
             digests[key].get<std::string>() != hex(value);
    };
    if (differs("attributes", attributes_digest(data.attributes)))
      return "its case or loop state fails its checksum (the file is damaged)";
    for (const auto& g : data.groups) {
      if (differs(g.name + "/id", summed(comm, ids_digest(g.id))))
        return fmt::format("its dataset {}/id fails its checksum (the file is damaged)", g.name);
      for (std::size_t f = 0; f < g.names.size(); ++f)
        if (differs(g.name + "/" + g.names[f],
                    summed(comm, field_digest(g.id, g.fields[f], g.ncomp[f]))))
          return fmt::format("its dataset {}/{} fails its checksum (the file is damaged)", g.name,
                             g.names[f]);
    }
  }
  for (const auto& g : data.groups)  // the lowest rank with a problem speaks
    if (std::string problem = first_error(comm, value_problem(g)); !problem.empty()) return problem;
  return {};
}

}  // namespace hybridsph::io
