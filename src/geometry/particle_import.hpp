// Fluid particles imported from a file (issue 10): CSV (x, y[, z][, vx, vy[, vz]] per row) or
// HDF5 (an N x D or N x 3 dataset of positions, optionally one of velocities; a snapshot's
// fluid/position and fluid/velocity read as they are).
#pragma once

#include "hybridsph/case.hpp"

#include <stdexcept>
#include <string>

namespace hybridsph::geometry {

/// A file that cannot be read as particles: `what()` says why; `line` is the CSV line at fault
/// (0: none).
class ImportError : public std::runtime_error {
 public:
  ImportError(const std::string& what, int at = 0) : std::runtime_error(what), line(at) {}
  int line;
};

/// Rows of D numbers (positions) or 2 D numbers (positions, velocities), separated by commas
/// or blanks; blank lines and lines starting with '#' are skipped, and so is a first row of
/// words (a header). Every row has the same number of columns.
ImportedParticles read_csv_particles(const std::string& path, int dim);

/// Dataset `positions` (N x D, N x 3 with the extra components ignored, or N in 1D) and,
/// unless `velocities` is empty, dataset `velocities` of the same shape.
ImportedParticles read_hdf5_particles(const std::string& path, int dim,
                                      const std::string& positions, const std::string& velocities);

}  // namespace hybridsph::geometry
