// What a run reports: conserved quantities, timers reduced over ranks, and the summary
// (printed at the end and written to DIR/summary.json).
#pragma once

#include "hybridsph/phase.hpp"
#include "hybridsph/scene.hpp"

#include <mpi.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace hybridsph {

struct Diagnostics {
  double mass = 0.0;
  std::array<double, 3> momentum{0, 0, 0};
  double kinetic = 0.0;
  double gravity = 0.0;            ///< -sum m g . x
  double potential = 0.0;          ///< pair potential (hybrid)
  double heat = 0.0;               ///< sum m u
  double max_density_error = 0.0;  ///< max (rho - rho0) / rho0: compression
  /// Smallest signed distance of a fluid particle to a walled face of the domain [dx]
  /// (negative: past it; +inf without walls), and to the nearest boundary particle [dx].
  double min_wall_distance = 0.0;
  double min_wall_particle_distance = 0.0;
  double total() const { return kinetic + gravity + potential + heat; }
};

/// Phase counters over the run: each step's value (summed or maxed over ranks, as the phase
/// published it), then its total, mean and maximum over steps.
class StepCounters {
 public:
  struct Series {
    double total = 0.0, max = 0.0;
    std::int64_t steps = 0;
    double mean() const { return steps ? total / static_cast<double>(steps) : 0.0; }
  };
  /// Collective. Every rank must publish the same keys (phases set their keys every step).
  void add(MPI_Comm comm, const PhaseCounters& step);
  /// The same with the step's values already reduced over ranks: `sums` and `maxes` in the key
  /// order of step.sum and step.max (the stepper reduces them with its diagnostics).
  void add_reduced(const PhaseCounters& step, const std::vector<double>& sums,
                   const std::vector<double>& maxes);
  const std::map<std::string, Series>& series() const { return series_; }
  /// The series of an earlier part of the run (a restart from a checkpoint).
  void restore(std::map<std::string, Series> series) { series_ = std::move(series); }

 private:
  std::map<std::string, Series> series_;
};

struct RunReport {
  std::string case_name, method, decomposition;
  std::string status = "completed";  ///< or "diverged" (the watchdog stopped the run)
  std::string status_reason;         ///< what the watchdog found
  int dimension = 0, ranks = 1, snapshots = 0;
  std::int64_t steps = 0, n_fluid = 0, n_wall = 0;
  /// Fluid particles removed outside the domain (n_fluid counts those left at the end), and
  /// the mass, momentum and energy they carried (mass, momentum, kinetic, gravity, heat).
  std::int64_t n_fluid_removed = 0;
  Diagnostics removed{};
  double time = 0.0, wall_seconds = 0.0;
  /// This job's: its steps (steps - start_step) times the particles over its wall time.
  double particle_steps_per_second = 0.0;
  /// Where this job started: a restart at its checkpoint's step and time, else at 0.
  bool restarted = false;
  std::int64_t start_step = 0;
  double start_time = 0.0;
  std::vector<std::string> phases;
  // Per-section seconds on this rank; write_summary() reduces them over ranks.
  std::vector<std::string> timer_names;
  std::vector<double> timer_seconds, timer_max, timer_mean;
  /// The same sections' thread CPU seconds (Timers::cpu_seconds), reduced alike.
  std::vector<double> timer_cpu, timer_cpu_max, timer_cpu_mean;
  double comm_seconds = 0.0, comm_share = 0.0, load_imbalance = 1.0, bytes_sent = 0.0;
  /// Memory (this rank's on entry to write_summary(); there reduced over ranks): peak resident
  /// set (getrusage), and the peaks of the neighbour lists' and the particle arrays' capacities.
  double peak_rss = 0.0, list_bytes = 0.0, particle_bytes = 0.0;
  double peak_rss_max = 0.0, peak_rss_total = 0.0, list_bytes_max = 0.0, particle_bytes_max = 0.0;
  Diagnostics first, last;
  std::map<std::string, StepCounters::Series> counters;
  double max_density_error = 0.0;
  /// Over every step of the run [dx]: Diagnostics::min_wall_distance (and when first reached),
  /// Diagnostics::min_wall_particle_distance.
  double min_wall_distance = 0.0, min_wall_particle_distance = 0.0, min_wall_time = 0.0;
  /// Largest E(t) - E(0) of Diagnostics::total() over every step, and its time.
  double max_energy_rise = 0.0, max_energy_rise_time = 0.0;
  /// Largest fluid speed at the start of any step [m/s], and its time: a particle thrown out
  /// of the flow shows here long before the watchdog's speed bound (Resolved::speed_bound).
  double max_speed = 0.0, max_speed_time = 0.0;
  Resolved resolved;
};

/// Reduces the timers over ranks (collective), then rank 0 writes `path` as JSON.
void write_summary(MPI_Comm comm, const std::filesystem::path& path, RunReport& report);

/// The end-of-run table (rank 0).
void print_report(std::FILE* out, const RunReport& report);

}  // namespace hybridsph
