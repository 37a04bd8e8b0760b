// Checkpoint and restart: "a run interrupted and restarted ends bitwise where the
// uninterrupted run ends", for every method, also on another number of ranks. Each case runs
// uninterrupted on all ranks of the test's communicator; then on the first P - 1 ranks (1 on
// one rank) it is stopped by SIGUSR1 (raised by rank 0 during a step, as a batch scheduler
// would send it: the ranks agree on it in the step's reduction), which writes a checkpoint and
// exits with kExitInterrupted; the checkpoint is restarted on all P ranks. The final snapshots
// must agree in every array, bit for bit, and series.xmf must list the same snapshots.
#include "hybridsph/case.hpp"
#include "hybridsph/io/checkpoint.hpp"
#include "hybridsph/io/reader.hpp"
#include "hybridsph/simulation.hpp"

#include "support/mpi_checks.hpp"
#include "support/run_support.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <mpi.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace hybridsph {
namespace {

using testing::on_rank0;
using testing::read_text;
using testing::shared_temp_dir;

constexpr std::int64_t kSteps = 120;     // the whole run (time.max_steps)
constexpr std::int64_t kInterrupt = 47;  // SIGUSR1 during this step: checkpoint after it

/// fastest_first: the case is fastest at its start, so that the largest speed of the whole
/// run lies before the interrupt, where only the checkpoint can carry it to the restarted run
/// (in a run that speeds up the restarted run finds its largest speed again by itself).
void expect_restart_bitwise(const std::string& yaml, const std::string& tag,
                            bool fastest_first = false) {
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const std::string text =
      yaml + "time: {end: 10, cfl: 0.25, max_steps: " + std::to_string(kSteps) +
      "}\noutput: {interval: 0.004, fields: [" + "velocity, density, pressure]}\n";
  const Case c = parse_case_text(text, tag + ".yaml");
  const auto dir = shared_temp_dir(tag);
  RunOptions options;
  options.progress = false;
  options.case_yaml = text;

  // Uninterrupted, on all ranks.
  options.output_dir = dir / "whole";
  ASSERT_EQ(run_case(MPI_COMM_WORLD, c, options), 0);

  // Interrupted, on the first max(1, P - 1) ranks.
  const int first_ranks = std::max(1, size - 1);
  MPI_Comm part = MPI_COMM_NULL;
  MPI_Comm_split(MPI_COMM_WORLD, rank < first_ranks ? 0 : MPI_UNDEFINED, rank, &part);
  if (part != MPI_COMM_NULL) {
    options.output_dir = dir / "parts";
    options.signal_at_step = kInterrupt;
    EXPECT_EQ(run_case(part, c, options), kExitInterrupted);
    MPI_Comm_free(&part);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  const auto checkpoint = checkpoint_path(dir / "parts", 0);
  ASSERT_TRUE(std::filesystem::exists(checkpoint));
  EXPECT_NE(read_text(dir / "parts" / "summary.json").find("\"interrupted\""), std::string::npos);

  // Restarted, on all ranks: the case comes from the checkpoint.
  RunOptions again;
  again.progress = false;
  again.output_dir = dir / "parts";
  again.restart = checkpoint;
  const Case restored = restart_case(checkpoint);
  ASSERT_EQ(run_case(MPI_COMM_WORLD, restored, again), 0);

  // rank 0's comparison in a function of its own: a failed ASSERT still reaches the barrier
  on_rank0([&] {
    const std::string series = read_text(dir / "whole" / "series.xmf");
    EXPECT_EQ(read_text(dir / "parts" / "series.xmf"), series) << "series.xmf differs";
    int last = 0;
    while (std::filesystem::exists(dir / "whole" / fmt::format("snapshot_{:05d}.h5", last + 1)))
      ++last;
    ASSERT_GT(last, 2);
    EXPECT_FALSE(
        std::filesystem::exists(dir / "parts" / fmt::format("snapshot_{:05d}.h5", last + 1)));
    std::vector<std::string> groups{"fluid"};
    if (c.walls.any()) groups.push_back("wall");
    for (const auto& group : groups) {
      const std::string name = fmt::format("snapshot_{:05d}.h5", last);
      const auto whole = read_snapshot(dir / "whole" / name, group);
      const auto parts = read_snapshot(dir / "parts" / name, group);
      ASSERT_EQ(whole.step, kSteps);
      ASSERT_EQ(parts.step, kSteps);
      ASSERT_EQ(whole.time, parts.time);
      ASSERT_EQ(whole.names, parts.names);
      for (std::size_t f = 0; f < whole.names.size(); ++f) {
        if (whole.names[f] == "rank") continue;  // who held a row, not a result
        const auto& a = whole.fields[f];
        const auto& b = parts.fields[f];
        ASSERT_EQ(a.size(), b.size());
        std::size_t differ = 0;
        for (std::size_t k = 0; k < a.size(); ++k) differ += a[k] != b[k];
        EXPECT_EQ(differ, 0u) << group << "/" << whole.names[f]
                              << " differs bitwise after the restart";
      }
      if (group == "fluid") {
        double moved = 0.0;
        for (double v : whole.field("velocity")) moved = std::max(moved, std::abs(v));
        EXPECT_GT(moved, 0.0) << "the case must actually move";
      }
    }
    const std::string summary = read_text(dir / "parts" / "summary.json");
    EXPECT_NE(summary.find("\"completed\""), std::string::npos);
    // The run's records that span the checkpoint (largest speed, closest approach to a wall,
    // largest density error): the restarted run's are the uninterrupted run's.
    const auto whole_summary = nlohmann::json::parse(read_text(dir / "whole" / "summary.json"));
    const auto parts_summary = nlohmann::json::parse(summary);
    EXPECT_GT(whole_summary.at("max_speed").at("speed").get<double>(), 0.0);
    if (fastest_first) {
      EXPECT_EQ(whole_summary.at("max_speed").at("time").get<double>(), 0.0)
          << "the case must be fastest before the interrupt";
    }
    for (const char* key : {"max_speed", "walls", "max_density_error"})  // no walls: both absent
      EXPECT_EQ(whole_summary.value(key, nlohmann::json()),
                parts_summary.value(key, nlohmann::json()))
          << key << " differs after the restart";
    std::filesystem::remove_all(dir);
  });
  MPI_Barrier(MPI_COMM_WORLD);
}

// The dam-break column of tests/mpi/test_rank_independence.cpp, coarser.
const std::string kDam = R"(
dimension: 2
domain: {lo: [0, 0], hi: [0.8, 0.5]}
resolution: {dx: 0.025}
kernel: {type: cubic, support: 2.6}
fluid: [{box: {lo: [0, 0], hi: [0.25, 0.35]}}]
walls: {sides: [x-, x+, y-], layers: 3}
material: {rho0: 1000}
)";

TEST(RestartTest, WcsphBitwise) {
  expect_restart_bitwise(kDam + R"(method: {type: wcsph}
effects: {gravity: [0, -9.81], viscosity: {model: artificial, alpha: 0.05}}
)",
                         "restart_wcsph");
}

TEST(RestartTest, PcisphBitwise) {
  expect_restart_bitwise(kDam + R"(method: {type: pcisph}
effects: {gravity: [0, -9.81], viscosity: {model: artificial, alpha: 0.05}}
)",
                         "restart_pcisph");
}

// DFSPH: the warm starts (pressures and the last steps' dt) cross the checkpoint.
TEST(RestartTest, DfsphBitwise) {
  expect_restart_bitwise(kDam + R"(method: {type: dfsph}
effects: {gravity: [0, -9.81], viscosity: {model: artificial, alpha: 0.05}}
)",
                         "restart_dfsph");
}

// A column thrown upwards, slowed by gravity: fastest at the start, so the restarted run's
// largest speed (summary max_speed) is the checkpoint's record, not one it meets again.
TEST(RestartTest, RecordsBeforeTheInterrupt) {
  expect_restart_bitwise(R"(
dimension: 2
domain: {lo: [0, 0], hi: [0.8, 1.0]}
resolution: {dx: 0.025}
kernel: {type: cubic, support: 2.6}
fluid: [{box: {lo: [0.2, 0.1], hi: [0.45, 0.45]}, velocity: [0, 1.5]}]
material: {rho0: 1000}
method: {type: wcsph}
effects: {gravity: [0, -9.81], viscosity: {model: artificial, alpha: 0.05}}
)",
                         "restart_records", /*fastest_first=*/true);
}

// The hybrid: Newmark's a_prev, the clamp's heat (internal energy) cross the checkpoint.
TEST(RestartTest, HybridBitwise) {
  expect_restart_bitwise(kDam + R"(method: {type: hybrid}
effects: {gravity: [0, -9.81], viscosity: {model: damped, alpha: 0.05}}
)",
                         "restart_hybrid");
}

// A 2D gas shock tube (periodic across the tube): internal energy, adaptive smoothing lengths,
// and prepare() (the initial u and h from the seeds) must not run again on the restart.
// h_max_factor 1.5: the lists' radius (1.5 x the largest initial support, plus the skin) must
// fit across the periodic width 0.1.
TEST(RestartTest, GasBitwise) {
  expect_restart_bitwise(R"(
dimension: 2
domain: {lo: [-1.0, 0], hi: [1.0, 0.1]}
periodic: [y]
resolution: {dx: 0.02}
kernel: {type: cubic, support: 2.4}
fluid:
  - box: {lo: [-0.5, 0], hi: [0.0, 0.1]}
    dx: 0.01
    density: 1.0
    pressure: 1.0
    mass: 1.0e-4
  - box: {lo: [0.0, 0], hi: [0.5, 0.1]}
    density: 0.125
    pressure: 0.1
    mass: 5.0e-5
material: {rho0: 1.0}
method: {type: gas, gamma: 1.4, h_max_factor: 1.5}
)",
                         "restart_gas");
}

}  // namespace
}  // namespace hybridsph
