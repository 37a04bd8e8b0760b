// One run of a case: builds the scene, the decomposition and the phase list the case asks
// for, then steps: migrate + halo -> neighbours -> phases -> integrate -> diagnostics ->
// snapshots. Writes DIR/summary.json at the end.
#pragma once

#include "hybridsph/case.hpp"

#include <mpi.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace hybridsph {

struct RunOptions {
  std::filesystem::path output_dir = "out";
  bool progress = true;  ///< header, progress lines (at most one a second) and summary on rank 0
  /// Refuse a scene whose memory estimate per rank exceeds this many bytes; 0: the node's
  /// physical memory shared by the ranks on the node.
  double max_memory_per_rank = 0.0;
  /// Use an output folder that holds an earlier run, removing that run's files first. Without
  /// it such a folder is refused; a folder with other files is refused either way.
  bool overwrite = false;
  /// Verlet skin of the neighbour lists in units of the support radius: candidates within
  /// (1 + skin) H are listed and reused until some particle has moved more than skin H / 2
  /// (0: rebuilt every step). 0.2 measured fastest on the 3D dam break (docs/benchmarks.md).
  double skin = 0.2;
  /// Also keep the lists while every two neighbouring cells' particles have moved apart by at
  /// most the skin (RelativeListReuse, hybridsph/list_reuse.hpp), though some particle has
  /// moved more than half of it: --list-reuse relative (true) or verlet (false).
  bool relative_reuse = true;
  /// Checkpoint and restart (hybridsph/io/checkpoint.hpp). `restart`: the checkpoint to
  /// continue from (the case must be restart_case() of it, output_dir its folder); empty: a
  /// new run. `checkpoint_every_wall`: seconds of wall time between checkpoints (0: none).
  std::filesystem::path restart;
  double checkpoint_every_wall = 0.0;
  /// The case as the user gave it, stored in each checkpoint so that a restart rebuilds the
  /// same Case: the YAML text (empty: read from Case::source) and the --set overrides.
  std::string case_yaml;
  std::vector<std::string> case_overrides;
  /// Testing: rank 0 raises SIGUSR1 to itself during this step (-1: never), as a batch
  /// scheduler would.
  std::int64_t signal_at_step = -1;
};

/// The file that marks a folder as a hybridsph run's output (what --overwrite may clear).
inline constexpr const char* kRunMarker = ".hybridsph-run";

/// The exit status of a run the watchdog stopped (bad input is 2).
inline constexpr int kExitDiverged = 3;

/// The exit status of a run that SIGTERM or SIGUSR1 stopped after writing a checkpoint
/// (summary.json with "status": "interrupted" names it).
inline constexpr int kExitInterrupted = 4;

/// The exit status of a run whose peak resident set passed --max-memory on some rank: it wrote
/// a checkpoint and stopped (summary.json "status": "memory").
inline constexpr int kExitMemory = 5;

/// The case stored in a checkpoint (its YAML text and --set overrides, parsed again), and the
/// overrides in `overrides` if not null. Every rank may call it (serial read). Throws
/// CaseError ("--restart") for a file that is not a checkpoint.
Case restart_case(const std::filesystem::path& checkpoint,
                  std::vector<std::string>* overrides = nullptr);

/// Runs the case on `comm`; returns 0 on success, kExitDiverged when the watchdog stopped it
/// (its message printed by rank 0, summary.json with "status": "diverged"). Throws CaseError for
/// input that only the set-up can reject (identically on every rank), std::exception for run-time
/// failures.
int run_case(MPI_Comm comm, const Case& c, const RunOptions& options);

/// The memory bound per rank that applies to `options` on `comm` [bytes] (collective).
double memory_bound_per_rank(MPI_Comm comm, const RunOptions& options);

/// Refuses (CaseError at resolution.dx) a scene whose estimated memory per rank, from
/// estimate_particles() and kBytesPerParticle, exceeds `bound` bytes; nothing is allocated.
void check_memory(const Case& c, int ranks, double bound);

}  // namespace hybridsph
