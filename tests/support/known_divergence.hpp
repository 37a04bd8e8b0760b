// A registered known failure whose run does not survive: the run's watchdog stops it
// (summary.json status "diverged", exit kExitDiverged; docs/case-file.md). The figure asserted
// is the simulated time at which it stops, in its measured band (tests/support/known_failure.hpp).
#pragma once

#include "hybridsph/case.hpp"
#include "hybridsph/simulation.hpp"
#include "support/known_failure.hpp"
#include "support/mpi_checks.hpp"
#include "support/run_support.hpp"

#include <gtest/gtest.h>
#include <mpi.h>

#include <filesystem>
#include <iostream>
#include <string>

namespace hybridsph::testing {

/// Runs `c` on MPI_COMM_WORLD (collective) and checks on rank 0 that the watchdog stopped it at a
/// time in `band`; prints one line, `label` first, with the time and the step.
inline void expect_diverged(const Case& c, const std::string& tag, const std::string& label,
                            Band band) {
  const auto dir = shared_temp_dir(tag);
  RunOptions options;
  options.progress = false;
  options.output_dir = dir;
  const int status = run_case(MPI_COMM_WORLD, c, options);
  on_rank0([&] {
    const std::string json = read_text(dir / "summary.json");
    const bool diverged = json.find("\"status\": \"diverged\"") != std::string::npos;
    const double t = json_number(json, "", "time"), steps = json_number(json, "", "steps");
    std::cout << label << ": exit " << status << ", status "
              << (diverged ? "diverged" : "not diverged") << ", stopped at t = " << t << " s, step "
              << steps << "\n";
    EXPECT_NE(status, 0) << "the run completed";
    EXPECT_TRUE(diverged) << "summary.json status is not \"diverged\"";
    EXPECT_PRED_FORMAT2(in_band, t, band) << "the time the watchdog stopped the run, s";
    std::filesystem::remove_all(dir);
  });
  MPI_Barrier(MPI_COMM_WORLD);
}

}  // namespace hybridsph::testing
