// "Rank count changes speed, never results": the same case run on all ranks of the test's
// communicator and on rank 0 alone gives bitwise identical particle positions after 200 steps
// (walled dam break; fully periodic shear flow, which exercises periodic images across ranks;
// PCISPH's and DFSPH's iterative solvers), with both decompositions: slabs and a METIS partition
// of the cell graph, and METIS re-partitioned mid-run (the all-rank run is made once with each,
// the 1-rank run is the reference).
// tests/CMakeLists.txt runs this binary on 1, 2, 3, 4 and 8 ranks.
#include "hybridsph/case.hpp"
#include "hybridsph/output.hpp"
#include "hybridsph/simulation.hpp"

#include "support/mpi_checks.hpp"
#include "support/run_support.hpp"

#include <gtest/gtest.h>
#include <mpi.h>

#include <filesystem>
#include <string>
#include <vector>

namespace hybridsph {
namespace {

using testing::json_number;
using testing::on_rank0;
using testing::read_text;
using testing::shared_temp_dir;

/// `repartitions`: whether the eager METIS run must have re-partitioned (the balance is checked
/// at the first neighbour-list rebuild from step 100 on; a run whose Verlet lists never need a
/// rebuild after step 0 never checks).
/// `relative`: whether the lists must have been kept by the relative criterion at some step
/// (RelativeListReuse, summary.json counters.lists_kept_relative), so that its exchange of
/// cell boxes between ranks is part of the comparison.
void expect_same_positions(const std::string& yaml, const std::string& tag,
                           bool repartitions = true, bool relative = false) {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  const auto dir = shared_temp_dir(tag);
  RunOptions options;
  options.progress = false;
  // "metis_eager": METIS re-partitioned at the first balance check (imbalance bound just above
  // 1), so that the re-partition and the migration it causes are part of the comparison.
  const std::vector<std::string> kinds{"slabs", "metis", "metis_eager"};
  for (const auto& kind : kinds) {
    std::vector<std::string> set{"decomposition.type=" + kind.substr(0, kind.find('_'))};
    if (kind == "metis_eager") set.push_back("decomposition.imbalance=1.000001");
    const Case c = parse_case_text(yaml, tag + ".yaml", set);
    options.output_dir = dir / kind;
    ASSERT_EQ(run_case(MPI_COMM_WORLD, c, options), 0) << kind;
  }
  int nranks = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &nranks);
  if (rank == 0 && nranks > 1 && repartitions) {
    const std::string summary = read_text(dir / "metis_eager" / "summary.json");
    EXPECT_NE(summary.find("re-cut"), std::string::npos) << "METIS never re-partitioned";
  }
  if (rank == 0 && relative) {
    for (const auto& kind : kinds) {
      const std::string summary = read_text(dir / kind / "summary.json");
      EXPECT_GT(json_number(summary, "lists_kept_relative", "total"), 0.0)
          << kind << ": the relative criterion never kept the lists";
    }
  }
  // The 1-rank reference and the comparison on rank 0, in a function of their own: a failed
  // ASSERT returns from it and rank 0 still meets the other ranks at the barrier.
  on_rank0([&] {
    const Case c = parse_case_text(yaml, tag + ".yaml");
    options.output_dir = dir / "one";
    ASSERT_EQ(run_case(MPI_COMM_SELF, c, options), 0);
    const auto one = read_snapshot(dir / "one" / "snapshot_00001.h5", "fluid");
    ASSERT_EQ(one.step, 200);
    const auto& xo = one.field("position");
    const auto& vo = one.field("velocity");
    double moved = 0.0;
    for (double v : vo) moved = std::max(moved, std::abs(v));
    EXPECT_GT(moved, 0.0) << "the case must actually move";
    for (const auto& kind : kinds) {
      SCOPED_TRACE("decomposition " + kind);
      const auto all = read_snapshot(dir / kind / "snapshot_00001.h5", "fluid");
      ASSERT_EQ(all.step, 200);
      ASSERT_EQ(all.count, one.count);
      const auto& xa = all.field("position");
      ASSERT_EQ(xa.size(), xo.size());
      std::size_t differ = 0;
      for (std::size_t k = 0; k < xa.size(); ++k) differ += xa[k] != xo[k];
      EXPECT_EQ(differ, 0u) << "positions differ bitwise between rank counts";
      const auto& va = all.field("velocity");
      ASSERT_EQ(va.size(), vo.size());
      differ = 0;
      for (std::size_t k = 0; k < va.size(); ++k) differ += va[k] != vo[k];
      EXPECT_EQ(differ, 0u) << "velocities differ bitwise between rank counts";
    }
    std::filesystem::remove_all(dir);
  });
  MPI_Barrier(MPI_COMM_WORLD);
}

TEST(RankIndependenceTest, DamBreakBitwise) {
  expect_same_positions(R"(
dimension: 2
domain: {lo: [0, 0], hi: [1.2, 0.6]}
resolution: {dx: 0.02}
kernel: {type: wendland_c2, support: 2.4}
fluid: [{box: {lo: [0, 0], hi: [0.3, 0.4]}}]
walls: {sides: [x-, x+, y-], layers: 3}
material: {rho0: 1000}
method: {type: wcsph}
time: {end: 10, cfl: 0.25, max_steps: 200}
output: {interval: 100, fields: [velocity, density, pressure]}
effects: {gravity: [0, -9.81], viscosity: {model: artificial, alpha: 0.05}}
)",
                        "dam", true, true);
}

// The hybrid method, the paper's reading: pair potential, clamp (Jacobi corrections of positions
// and velocities), Newmark density and damped viscosity, on a collapsing column.
TEST(RankIndependenceTest, HybridDamBreakBitwise) {
  expect_same_positions(R"(
dimension: 2
domain: {lo: [0, 0], hi: [1.2, 0.6]}
resolution: {dx: 0.02}
kernel: {type: cubic, support: 2.6}
fluid: [{box: {lo: [0, 0], hi: [0.3, 0.4]}}]
walls: {sides: [x-, x+, y-], layers: 3}
material: {rho0: 1000}
method: {type: hybrid, reading: paper}
time: {end: 10, cfl: 0.25, max_steps: 200}
output: {interval: 100, fields: [velocity, density, pressure]}
effects: {gravity: [0, -9.81], viscosity: {model: damped, alpha: 0.05}}
)",
                        "hybrid_dam",
                        // the clamped column barely moves: its lists are built once in 200
                        // steps (summary.json counters.neighbour_rebuild total 1)
                        false);
}

// PCISPH: the predictor-corrector loop iterates to a global density error (reduced over ranks).
TEST(RankIndependenceTest, PcisphDamBreakBitwise) {
  expect_same_positions(R"(
dimension: 2
domain: {lo: [0, 0], hi: [1.2, 0.6]}
resolution: {dx: 0.02}
kernel: {type: cubic, support: 2.0}
fluid: [{box: {lo: [0, 0], hi: [0.3, 0.4]}}]
walls: {sides: [x-, x+, y-], layers: 2}
material: {rho0: 1000}
method: {type: pcisph}
time: {end: 10, cfl: 0.25, max_steps: 200}
output: {interval: 100, fields: [velocity, density, pressure]}
effects: {gravity: [0, -9.81], viscosity: {model: artificial, alpha: 0.05}}
)",
                        "pcisph_dam", true, true);
}

// DFSPH: both solvers iterate to global error targets (exact integer reductions), with warm
// starts carried by the particles across migrations.
TEST(RankIndependenceTest, DfsphDamBreakBitwise) {
  expect_same_positions(R"(
dimension: 2
domain: {lo: [0, 0], hi: [1.2, 0.6]}
resolution: {dx: 0.02}
kernel: {type: cubic, support: 2.6}
fluid: [{box: {lo: [0, 0], hi: [0.3, 0.4]}}]
walls: {sides: [x-, x+, y-], layers: 3}
material: {rho0: 1000}
method: {type: dfsph}
time: {end: 10, cfl: 0.25, max_steps: 200}
output: {interval: 100, fields: [velocity, density, pressure]}
effects: {gravity: [0, -9.81], viscosity: {model: artificial, alpha: 0.05}}
)",
                        "dfsph_dam", true, true);
}

// The hybrid method, the eos reading: EOS on the displacement density, core and cohesion pair
// forces, clamp on the core.
TEST(RankIndependenceTest, HybridEosDamBreakBitwise) {
  expect_same_positions(R"(
dimension: 2
domain: {lo: [0, 0], hi: [1.2, 0.6]}
resolution: {dx: 0.02}
kernel: {type: cubic, support: 2.6}
fluid: [{box: {lo: [0, 0], hi: [0.3, 0.4]}}]
walls: {sides: [x-, x+, y-], layers: 3}
material: {rho0: 1000}
method: {type: hybrid, reading: eos}
time: {end: 10, cfl: 0.25, max_steps: 200}
output: {interval: 100, fields: [velocity, density, pressure]}
effects: {gravity: [0, -9.81], viscosity: {model: damped, alpha: 0.05}}
)",
                        "hybrid_eos_dam", true, true);
}

// The hybrid method, the projection reading: Jacobi density projection (a global
// reduction decides the passes), cohesion.
TEST(RankIndependenceTest, HybridProjectionDamBreakBitwise) {
  expect_same_positions(R"(
dimension: 2
domain: {lo: [0, 0], hi: [1.2, 0.6]}
resolution: {dx: 0.02}
kernel: {type: cubic, support: 2.6}
fluid: [{box: {lo: [0, 0], hi: [0.3, 0.4]}}]
walls: {sides: [x-, x+, y-], layers: 3}
material: {rho0: 1000}
method: {type: hybrid, reading: projection}
time: {end: 10, cfl: 0.25, max_steps: 200}
output: {interval: 100, fields: [velocity, density, pressure]}
effects: {gravity: [0, -9.81], viscosity: {model: damped, alpha: 0.05}}
)",
                        "hybrid_projection_dam", true, true);
}

// The tank is 1.0 m long so that its cells (support + Verlet skin, 0.106 m) give the slabs one
// layer per rank at 8 ranks.
TEST(RankIndependenceTest, DamBreak3DBitwise) {
  expect_same_positions(R"(
dimension: 3
domain: {lo: [0, 0, 0], hi: [1.0, 0.2, 0.4]}
resolution: {dx: 0.04}
kernel: {type: wendland_c2, support: 2.2}
fluid: [{box: {lo: [0, 0, 0], hi: [0.2, 0.2, 0.32]}}]
walls: {sides: [x-, x+, y-, y+, z-], layers: 3}
material: {rho0: 1000}
method: {type: wcsph}
time: {end: 10, cfl: 0.25, max_steps: 200}
output: {interval: 100, fields: [velocity, density]}
effects: {gravity: [0, 0, -9.81], viscosity: {model: artificial, alpha: 0.05}}
)",
                        "dam3d", true, true);
}

// 1D gas (Sod-like states, equal masses), the energy equation and conductivity across ranks.
// The domain leaves room for the end particles that expand into vacuum (a particle that left
// the domain would be removed, and this test compares every particle's position).
TEST(RankIndependenceTest, ShockTube1DBitwise) {
  expect_same_positions(R"(
dimension: 1
domain: {lo: [-1.5], hi: [1.5]}
resolution: {dx: 0.01}
kernel: {type: cubic, support: 2.4}
fluid:
  - box: {lo: [-0.6], hi: [0.0]}
    dx: 0.00125
    density: 1.0
    pressure: 1.0
    mass: 0.00125
  - box: {lo: [0.0], hi: [0.6]}
    density: 0.125
    pressure: 0.1
    mass: 0.00125
material: {rho0: 1.0}
method: {type: gas, gamma: 1.4}
time: {end: 10, cfl: 0.25, max_steps: 200}
output: {interval: 100, fields: [velocity, density, pressure, internal_energy]}
)",
                        "tube");
}

// 1D gas in a closed tube (reflecting walls: mirror images), adaptive smoothing lengths and the
// Cullen & Dehnen switch (per-particle alpha and div v carried between steps).
TEST(RankIndependenceTest, ClosedShockTube1DBitwise) {
  expect_same_positions(R"(
dimension: 1
domain: {lo: [-0.5], hi: [0.5]}
walls: {sides: [x-, x+]}
resolution: {dx: 0.01}
kernel: {type: cubic, support: 2.4}
fluid:
  - box: {lo: [-0.5], hi: [0.0]}
    dx: 0.00125
    density: 1.0
    pressure: 1.0
    mass: 0.00125
  - box: {lo: [0.0], hi: [0.5]}
    density: 0.125
    pressure: 0.1
    mass: 0.00125
material: {rho0: 1.0}
method: {type: gas, gamma: 1.4, av_switch: cullen_dehnen}
time: {end: 10, cfl: 0.25, max_steps: 200}
output: {interval: 100, fields: [velocity, density, pressure, internal_energy]}
)",
                        "closed_tube");
}

TEST(RankIndependenceTest, PeriodicShearBitwise) {
  expect_same_positions(R"(
dimension: 2
domain: {lo: [0, 0], hi: [1.0, 0.5]}
periodic: [x, y]
resolution: {dx: 0.025}
kernel: {type: quintic, support: 3.0}
fluid:
  - box: {lo: [0, 0], hi: [1.0, 0.25]}
    velocity: [1.0, 0.1]
  - box: {lo: [0, 0.25], hi: [1.0, 0.5]}
    velocity: [-1.0, 0.0]
material: {rho0: 1000, viscosity: 1.0e-3}
method: {type: wcsph, c0: 20}
time: {end: 10, dt: 2.0e-4, max_steps: 200}
output: {interval: 100, fields: [velocity, density]}
effects: {viscosity: {model: laminar}}
)",
                        "shear");
}

}  // namespace
}  // namespace hybridsph
