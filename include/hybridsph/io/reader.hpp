// Reading a snapshot back (serial, any rank): what the tests and tools compare against.
#pragma once

#include "hybridsph/io/snapshot.hpp"

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace hybridsph {

/// One group of a snapshot: fields by name (in alphabetical order, `id` and `rank` included,
/// converted to double), rows in id order, and every attribute of the file's root.
struct SnapshotData {
  double time = 0.0;
  std::int64_t step = 0;
  int dimension = 0;
  std::int64_t count = 0;
  std::vector<std::string> names;
  std::vector<std::vector<double>> fields;  ///< parallel to names, count x ncomp each
  std::vector<int> ncomp;
  /// Every root attribute, time, step and dimension included: integers as std::int64_t,
  /// floating-point numbers as double, strings as std::string.
  std::map<std::string, SnapshotAttribute::Value> attributes;
  const std::vector<double>& field(const std::string& name) const;
};

/// Throws std::runtime_error when the file or the group is missing or unreadable.
SnapshotData read_snapshot(const std::filesystem::path& file, const std::string& group);

}  // namespace hybridsph
