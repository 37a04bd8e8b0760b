// A phase is one unit of the step pipeline (pressure, clamp, density, viscosity, body force).
// It declares its contract: the fields it needs on ghosts, the fields it writes, and which of
// them must be refreshed on ghosts before a later phase reads them, and the hook of the step it
// subscribes to. The method's room builds the list of phases from the case; an effect the case
// does not name has no phase at all.
#pragma once

#include "hybridsph/kernel.hpp"
#include "hybridsph/neighbours.hpp"
#include "hybridsph/particles.hpp"

#include <mpi.h>

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace hybridsph {

/// The points of a step a phase subscribes to, called in this order (phases of one hook in the
/// order the method built them):
///   neighbour search -> PreForce -> Force -> PressureSolve -> integrate -> PostIntegrate
enum class Hook {
  PreForce,       ///< positions fresh, no force yet (DFSPH's divergence-free solve on v)
  Force,          ///< pressure, clamp, density, viscosity, body forces
  PressureSolve,  ///< every other force known (PCISPH's and DFSPH's predictor-correctors)
  PostIntegrate,  ///< positions and velocities moved; ghosts refreshed first (position-based)
};

inline const char* to_string(Hook h) {
  switch (h) {
    case Hook::PreForce:
      return "pre-force";
    case Hook::Force:
      return "force";
    case Hook::PressureSolve:
      return "pressure-solve";
    case Hook::PostIntegrate:
      return "post-integrate";
  }
  return "?";
}

/// Per-step counters a phase may publish (summed or maxed over ranks by the stepper).
struct PhaseCounters {
  std::map<std::string, double> sum;  ///< e.g. "pairs_clamped", "heat"
  std::map<std::string, double> max;  ///< e.g. "max_compression", "iterations"
};

template <int D>
struct StepContext {
  Particles<D>& particles;
  const NeighbourList<D>& neighbours;
  const SmoothingKernel<D>& kernel;
  MPI_Comm comm;  ///< for reductions inside a phase (e.g. PCISPH's global density error)
  /// Sends fresh values of the given fields to the ghosts (collective): for phases that
  /// iterate, such as PCISPH's corrector loop.
  std::function<void(FieldSet)> refresh_ghosts;
  double dt = 0.0;  ///< the step about to be taken (known before the phases run)
  double time = 0.0;
  std::int64_t step = 0;
  /// False in the final evaluation of a run: the state is evaluated for output and diagnostics
  /// and no step follows (a predictor-corrector has nothing to predict).
  bool step_follows = true;
  PhaseCounters counters;
  /// The fluid particles of the run at this step, over all ranks: the scene's, less those
  /// removed outside the domain (0 where no simulation sets it, e.g. a unit test's context).
  std::int64_t fluid = 0;
};

/// A count over the fluid as a fraction of the step's fluid (StepContext::fluid), for a counter
/// summed over ranks; 0 when the context has no fluid count.
inline double fluid_fraction(double count, std::int64_t fluid) {
  return fluid > 0 ? count / static_cast<double>(fluid) : 0.0;
}

template <int D>
class Phase {
 public:
  virtual ~Phase() = default;
  virtual std::string name() const = 0;
  /// The point of the step it runs at.
  virtual Hook hook() const { return Hook::Force; }
  /// Fields this phase reads on neighbours (ghosts must carry them).
  virtual FieldSet reads() const { return {}; }
  /// Optional fields this phase needs allocated (reads or writes).
  virtual FieldSet fields() const { return {}; }
  /// Fields written by this phase that a later phase reads on ghosts: refreshed right after.
  virtual FieldSet refresh_after() const { return {}; }
  /// Whether the phase reads the neighbour lists of wall particles (a sum over a wall's own
  /// neighbours, e.g. PCISPH's extrapolated wall pressure). Walls get lists only if some phase
  /// says so; as neighbours of fluid particles they are always listed. The safe default is yes.
  virtual bool wall_neighbours() const { return true; }
  /// With wall_neighbours(): whether the phase reads only the fluid partners in a wall's list
  /// (the Adami wall pressure: a sum over the fluid around a wall). If every phase that reads
  /// walls' lists says so, walls list their fluid neighbours only (a wall's wall partners are
  /// most of its list and the walls outnumber the fluid). The safe default is no.
  virtual bool wall_fluid_partners_only() const { return false; }
  /// Whether the phase reads the kernel values cached per pair: W (NeighbourList::w) and
  /// dW/dr / r (NeighbourList::g). Each is cached only if some phase says so; a value only one
  /// phase needs is better computed there. The safe default is yes.
  virtual bool cached_w() const { return true; }
  virtual bool cached_g() const { return true; }
  /// Whether the phase reads the summation density the neighbour list makes as it selects the
  /// pairs (into the particles' rho, NeighbourList::select) at the step's positions. A
  /// phase that reads W only for that sum says so instead of cached_w(). Default: no.
  virtual bool summed_density() const { return false; }
  /// Called once after the scene is set up and before the first step (e.g. calibration).
  virtual void prepare(StepContext<D>&) {}
  virtual void run(StepContext<D>& ctx) = 0;
  /// This rank's share of the phase's potential energy in the state of the last run() (e.g. the
  /// hybrid's pair potential); summed over ranks into the energy budget.
  virtual double potential_energy() const { return 0.0; }
  /// This rank's largest stable step after the last run() (e.g. the gas's per-particle signal
  /// velocity criterion with its own smoothing lengths); infinite: no limit of its own. When
  /// some phase has one, the MIN over phases and ranks replaces the stepper's CFL estimate from
  /// the case's single smoothing length and c0 (the first step, before any run(), keeps it).
  virtual double time_step_limit() const { return std::numeric_limits<double>::infinity(); }
  /// What the phase carries from one step to the next besides the particle arrays (e.g.
  /// DFSPH's last dt), as named numbers, the same on every rank: a checkpoint saves them and a
  /// restart gives them back through restore_state() (prepare() does not run on a restart).
  virtual std::map<std::string, double> saved_state() const { return {}; }
  virtual void restore_state(const std::map<std::string, double>&) {}
};

template <int D>
using PhaseList = std::vector<std::unique_ptr<Phase<D>>>;

}  // namespace hybridsph
