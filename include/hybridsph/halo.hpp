// Communication of particles between ranks: migration (ownership moves to the rank that owns
// the particle's cell) and halo (ghost copies of the particles in cells next to a cell that
// another rank owns, or next to a periodic face). Both work from the cell -> rank map alone,
// so they serve any Decomposition. Periodic images are ghosts like any other: the one code
// path handles one rank and many.
#pragma once

#include "hybridsph/decomposition.hpp"
#include "hybridsph/grid.hpp"
#include "hybridsph/particles.hpp"

#include <mpi.h>

#include <cstdint>
#include <vector>

namespace hybridsph {

struct CommStats {
  double seconds = 0.0;
  std::int64_t bytes_sent = 0;
  std::int64_t messages = 0;
};

template <int D>
class Halo {
 public:
  Halo(MPI_Comm comm, const CellGrid<D>& grid, const Decomposition& decomposition);

  /// Wraps positions along periodic axes and sends every local particle whose cell another
  /// rank owns to that rank (all enabled fields travel). Drops ghosts first. Collective.
  /// Returns the number of particles this rank sent.
  std::int64_t migrate(Particles<D>& particles);

  /// Rebuilds the ghost layer: copies of `fields` (plus mass, id, kind, position) of every
  /// local particle that lies in a cell next to another rank's cell or a periodic face.
  /// Collective. Remembers who was sent where, for refresh().
  void build(Particles<D>& particles, FieldSet fields);

  /// Sends fresh values of `fields` to the ghosts made by the last build(). Collective. Only
  /// the fields travel (a ghost's mass, id and kind are those of its build), field by field;
  /// position and velocity only for fluid ghosts (kWallConstant).
  void refresh(Particles<D>& particles, FieldSet fields);

  /// Fields a build() sends whose values on walls never change: no wall particle moves (the
  /// stepper integrates the fluid only, no phase writes a wall's x or v), so a wall ghost keeps
  /// the position (image offset included) and velocity of its build and refresh() sends these
  /// for fluid ghosts only (the 3D dam break's ghosts are ~22 % walls: docs/scaling.md).
  static constexpr FieldSet kWallConstant{Field::Position, Field::Velocity};

  const CommStats& stats() const { return stats_; }
  std::size_t ghosts_sent() const { return send_index_.size(); }
  /// The ranks this one exchanges ghosts with (not itself).
  const std::vector<int>& neighbour_ranks() const { return neighbour_ranks_; }

 private:
  struct Target {
    int rank;
    int shift;  ///< index into shifts_ (the periodic image offset)
  };
  void compute_cell_targets();
  /// Alltoallv of packed doubles; `send` is grouped by destination rank. Migration only: after
  /// a re-cut of the decomposition a particle may move to any rank.
  std::vector<double> exchange(const std::vector<std::vector<double>>& send,
                               std::vector<int>& recv_counts);
  /// Point-to-point exchange with the neighbour ranks only (MPI_Isend / MPI_Irecv), the
  /// rank's own images copied locally; the result is ordered by source rank like exchange().
  /// `counts` returns the doubles received per source rank; with `counts_known` it holds them
  /// already (refresh: sizes follow from the build) and no counts are exchanged.
  std::vector<double> exchange_neighbours(const std::vector<std::vector<double>>& send,
                                          std::vector<int>& counts, bool counts_known);

  MPI_Comm comm_;
  int rank_ = 0, nranks_ = 1;
  CellGrid<D> grid_;
  const Decomposition* decomposition_;
  std::vector<Vec<D>> shifts_;                ///< 3^D image offsets, index 0 = none
  std::vector<std::vector<Target>> targets_;  ///< per cell: where its particles go as ghosts
  std::vector<std::size_t> send_index_;       ///< local particle of each ghost record sent,
  std::vector<int> send_shift_, send_rank_;   ///< ... with its image offset and destination
  std::vector<std::size_t> send_begin_;       ///< records [begin[r], begin[r + 1]) go to rank r
  /// Ranks that own a cell next to one of this rank's cells (the halo relation is symmetric:
  /// the ranks this one sends ghosts to are those it receives ghosts from), ascending.
  std::vector<int> neighbour_ranks_;
  std::vector<int> recv_records_;  ///< ghost records received from each rank at the last build
  /// The fluid records among them (kWallConstant fields travel for these only), on both sides in
  /// the build's order: sent records (indices into send_index_), grouped by destination as
  /// [send_fluid_begin_[r], send_fluid_begin_[r + 1]); received ghosts (particle indices),
  /// grouped by source as [recv_fluid_begin_[r], recv_fluid_begin_[r + 1]).
  std::vector<std::size_t> send_fluid_, send_fluid_begin_, recv_fluid_, recv_fluid_begin_;
  CommStats stats_;
};

}  // namespace hybridsph
