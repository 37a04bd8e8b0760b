// Experimental reference data of data/reference, read by the tests that check against it.
#pragma once

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace hybridsph::testing {

/// The file `name` of the repository's reference directory (data/reference, each file with its
/// source cited in data/reference/README.md). Empty if missing: the caller fails the test.
inline std::filesystem::path reference_file(const std::string& name) {
  const auto f = std::filesystem::path(HYBRIDSPH_SOURCE_DIR) / "data" / "reference" / name;
  return std::filesystem::exists(f) ? f : std::filesystem::path{};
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
