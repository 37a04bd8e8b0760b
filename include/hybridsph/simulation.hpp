// One run of a case: builds the scene, the decomposition and the phase list the case asks
// for, then steps: migrate + halo -> neighbours -> phases -> integrate -> diagnostics ->
// snapshots. Writes DIR/summary.json at the end.
#pragma once

#include "hybridsph/case.hpp"

#include <mpi.h>

#include <filesystem>

namespace hybridsph {

struct RunOptions {
  std::filesystem::path output_dir = "out";
  bool progress = true;  ///< header, progress lines (at most one a second) and summary on rank 0
  /// Verlet skin of the neighbour lists in units of the support radius: candidates within
  /// (1 + skin) H are listed and reused until some particle has moved more than skin H / 2
  /// (0: rebuilt every step). 0.2 measured fastest on the 3D dam break (docs/benchmarks.md).
  double skin = 0.2;
};

/// Runs the case on `comm`; returns 0 on success. Throws CaseError for input that only the
/// set-up can reject (identically on every rank), std::exception for run-time failures.
int run_case(MPI_Comm comm, const Case& c, const RunOptions& options);

}  // namespace hybridsph
