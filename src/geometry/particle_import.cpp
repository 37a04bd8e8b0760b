#include "geometry/particle_import.hpp"

#include <hdf5.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

namespace hybridsph::geometry {
namespace {

std::vector<std::string> split_row(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : line) {
    if (ch == ',' || ch == ' ' || ch == '\t' || ch == '\r' || ch == ';') {
      if (!cur.empty()) out.push_back(cur), cur.clear();
    } else {
      cur += ch;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

bool parse_number(const std::string& s, double& x) {
  const char* begin = s.c_str();
  char* end = nullptr;
  errno = 0;
  x = std::strtod(begin, &end);
  return end != begin && *end == '\0' && errno == 0 && std::isfinite(x);
}

/// Closes an HDF5 identifier on scope exit.
struct Owned {
  hid_t id;
  herr_t (*close)(hid_t);
  ~Owned() {
    if (id >= 0) close(id);
  }
};

/// Silences HDF5's error stack printing while it lives (the messages here say what failed).
struct QuietHdf5 {
  H5E_auto2_t func = nullptr;
  void* data = nullptr;
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &func, &data);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func, data); }
};

std::vector<Real3> read_dataset(hid_t file, const std::string& path, const std::string& name,
                                int dim) {
  if (H5Lexists(file, name.c_str(), H5P_DEFAULT) <= 0) {
    // H5Lexists needs every intermediate group to exist: check them one by one.
    throw ImportError(path + " has no dataset '" + name + "'");
  }
  Owned set{H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose};
  if (set.id < 0) throw ImportError("cannot open dataset '" + name + "' of " + path);
  Owned space{H5Dget_space(set.id), H5Sclose};
  const int rank = H5Sget_simple_extent_ndims(space.id);
  hsize_t dims[2] = {0, 0};
  if (rank < 1 || rank > 2)
    throw ImportError("dataset '" + name + "' of " + path + " is not a table");
  H5Sget_simple_extent_dims(space.id, dims, nullptr);
  const hsize_t columns = rank == 1 ? 1 : dims[1];
  if (!(columns == static_cast<hsize_t>(dim) || columns == 3))
    throw ImportError("dataset '" + name + "' of " + path + " has " + std::to_string(columns) +
                      " columns (expected " + std::to_string(dim) + " or 3)");
  std::vector<double> data(dims[0] * columns);
  if (!data.empty() &&
      H5Dread(set.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    throw ImportError("cannot read dataset '" + name + "' of " + path);
  std::vector<Real3> out(dims[0], Real3{0, 0, 0});
  for (hsize_t i = 0; i < dims[0]; ++i)
    for (int k = 0; k < dim; ++k) {
      out[i][k] = data[i * columns + k];
      if (!std::isfinite(out[i][k]))
        throw ImportError("dataset '" + name + "' of " + path + ": row " + std::to_string(i) +
                          " holds a value that is not a finite number");
    }
  return out;
}

}  // namespace

ImportedParticles read_csv_particles(const std::string& path, int dim) {
  std::ifstream in(path);
  if (!in) throw ImportError("cannot read " + path + ": " + std::strerror(errno));
  ImportedParticles out;
  std::string line;
  int number = 0;
  std::size_t columns = 0;
  bool first_row = true;
  while (std::getline(in, line)) {
    ++number;
    const auto start = line.find_first_not_of(" \t\r");
    if (start == std::string::npos || line[start] == '#') continue;
    const auto cells = split_row(line);
    std::vector<double> values;
    bool numeric = true;
    for (const auto& cell : cells) {
      double x = 0;
      if (!parse_number(cell, x)) {
        numeric = false;
        break;
      }
      values.push_back(x);
    }
    if (!numeric) {
      if (first_row) {  // a header
        first_row = false;
        continue;
      }
      throw ImportError(path + ":" + std::to_string(number) + ": '" + line.substr(0, 60) +
                            "' is not a row of numbers",
                        number);
    }
    first_row = false;
    const std::size_t d = static_cast<std::size_t>(dim);
    if (columns == 0) {
      if (values.size() != d && values.size() != 2 * d)
        throw ImportError(path + ":" + std::to_string(number) + ": a row of " +
                              std::to_string(values.size()) + " numbers (expected " +
                              std::to_string(d) + " for positions or " + std::to_string(2 * d) +
                              " for positions and velocities)",
                          number);
      columns = values.size();
      out.has_velocity = columns == 2 * d;
    } else if (values.size() != columns) {
      throw ImportError(path + ":" + std::to_string(number) + ": a row of " +
                            std::to_string(values.size()) + " numbers after rows of " +
                            std::to_string(columns),
                        number);
    }
    Real3 x{0, 0, 0}, v{0, 0, 0};
    for (std::size_t k = 0; k < d; ++k) x[k] = values[k];
    if (out.has_velocity)
      for (std::size_t k = 0; k < d; ++k) v[k] = values[d + k];
    out.x.push_back(x);
    if (out.has_velocity) out.v.push_back(v);
  }
  if (in.bad()) throw ImportError("cannot read " + path + ": " + std::strerror(errno));
  if (out.x.empty()) throw ImportError(path + " holds no particle (no row of numbers)");
  return out;
}

ImportedParticles read_hdf5_particles(const std::string& path, int dim,
                                      const std::string& positions, const std::string& velocities) {
  QuietHdf5 quiet;
  if (H5Fis_hdf5(path.c_str()) <= 0) throw ImportError(path + " is not an HDF5 file");
  Owned file{H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  if (file.id < 0) throw ImportError("cannot open " + path + " as an HDF5 file");
  ImportedParticles out;
  out.x = read_dataset(file.id, path, positions, dim);
  if (!velocities.empty()) {
    out.v = read_dataset(file.id, path, velocities, dim);
    if (out.v.size() != out.x.size())
      throw ImportError("dataset '" + velocities + "' of " + path + " has " +
                        std::to_string(out.v.size()) + " rows, '" + positions + "' " +
                        std::to_string(out.x.size()));
    out.has_velocity = true;
  }
  if (out.x.empty()) throw ImportError("dataset '" + positions + "' of " + path + " is empty");
  return out;
}

}  // namespace hybridsph::geometry
