// Helpers for tests that run whole cases in-process on MPI_COMM_WORLD.
#pragma once

#include "hybridsph/case.hpp"
#include "hybridsph/simulation.hpp"

#include <mpi.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace hybridsph::testing {

/// A fresh temporary directory, made by rank 0, whose name every rank receives.
inline std::filesystem::path shared_temp_dir(const std::string& tag) {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  char name[4096] = {0};
  if (rank == 0) {
    std::string templ =
        (std::filesystem::temp_directory_path() / ("hybridsph_" + tag + "_XXXXXX")).string();
    std::snprintf(name, sizeof name, "%s", mkdtemp(templ.data()));
  }
  MPI_Bcast(name, sizeof name, MPI_CHAR, 0, MPI_COMM_WORLD);
  return name;
}

/// Runs `c` quietly on MPI_COMM_WORLD into a fresh shared temporary directory; returns it
/// (empty on a failed run).
inline std::filesystem::path run_in_temp_dir(const Case& c, const std::string& tag) {
  const auto dir = shared_temp_dir(tag);
  RunOptions options;
  options.progress = false;
  options.output_dir = dir;
  return run_case(MPI_COMM_WORLD, c, options) == 0 ? dir : std::filesystem::path();
}

inline std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The number after `"key": ` in `json`, searched from the object `"section": {` (if given).
inline double json_number(const std::string& json, const std::string& section,
                          const std::string& key) {
  // The section is an object ("energy": {...}): a key of the same name with a number value
  // elsewhere (summary.json's "removed": {"energy": ...}) is not it.
  std::size_t at = section.empty() ? 0 : json.find("\"" + section + "\": {");
  if (at == std::string::npos) return NAN;
  at = json.find("\"" + key + "\":", at);
  if (at == std::string::npos) return NAN;
  return std::strtod(json.c_str() + at + key.size() + 3, nullptr);
}

}  // namespace hybridsph::testing
