// Experimental reference data of ../shared/reference (the project brief's, beside the
// repository; one level further up for a git worktree), read by the tests that check against it.
#pragma once

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace hybridsph::testing {

/// The file `name` of the reference directory: HYBRIDSPH_REFERENCE_DIR if set, else the first
/// `shared/reference` beside the source tree or up to three levels above it. Empty if missing.
inline std::filesystem::path reference_file(const std::string& name) {
  if (const char* env = std::getenv("HYBRIDSPH_REFERENCE_DIR"))
    return std::filesystem::path(env) / name;
  std::filesystem::path dir = HYBRIDSPH_SOURCE_DIR;
  for (int up = 0; up < 4; ++up, dir = dir.parent_path()) {
    const auto f = dir / ".." / "shared" / "reference" / name;
    if (std::filesystem::exists(f)) return f;
  }
  return {};
}

/// Martin & Moyce (1952)'s dam-break surge front, (T, Z) with T = t sqrt(2 g / a) and
/// Z = x_front / a, both column widths, sorted by T (empty if the file is missing: the caller
/// fails the test).
inline std::vector<std::pair<double, double>> martin_moyce() {
  std::vector<std::pair<double, double>> rows;
  const auto file = reference_file("dam_break_surge_front.csv");
  if (file.empty()) return rows;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("martin_moyce_1952,", 0) != 0) continue;
    std::stringstream s(line);
    std::string source, width, T, Z;
    std::getline(s, source, ',');
    std::getline(s, width, ',');
    std::getline(s, T, ',');
    std::getline(s, Z, ',');
    rows.emplace_back(std::stod(T), std::stod(Z));
  }
  std::sort(rows.begin(), rows.end());
  return rows;
}

}  // namespace hybridsph::testing
