// Which rank owns which cell. The halo and migration code only ever ask `owner(cell)`, so a
// slab cut, a METIS partition of the cell graph or anything else plugs in by filling the map.
#pragma once

#include "hybridsph/grid.hpp"

#include <mpi.h>

#include <cstdint>
#include <string>
#include <vector>

namespace hybridsph {

class Decomposition {
 public:
  Decomposition() = default;
  Decomposition(std::vector<int> owner, int nranks, std::string description)
      : owner_(std::move(owner)), nranks_(nranks), description_(std::move(description)) {}

  int owner(std::int64_t cell) const { return owner_[static_cast<std::size_t>(cell)]; }
  int nranks() const { return nranks_; }
  const std::vector<int>& owners() const { return owner_; }
  const std::string& description() const { return description_; }

 private:
  std::vector<int> owner_;
  int nranks_ = 1;
  std::string description_;
};

/// The longest axis of the grid (the slab direction).
template <int D>
int longest_axis(const CellGrid<D>& grid) {
  int axis = 0;
  for (int k = 1; k < D; ++k)
    if (grid.length(k) > grid.length(axis)) axis = k;
  return axis;
}

/// Slabs: contiguous ranges of cell layers along `axis`, cut at the quantiles of the global
/// per-layer work: the sum of `local_work` (one whole number per local particle, aligned with
/// `local_positions`; empty = 1 each) over the layer's particles on all ranks. Collective over
/// `comm`. Throws if there are fewer cell layers than ranks.
template <int D>
Decomposition slab_decomposition(MPI_Comm comm, const CellGrid<D>& grid,
                                 const std::vector<Vec<D>>& local_positions,
                                 const std::vector<int>& local_work, int axis);

/// METIS k-way partition of the cell graph: one vertex per cell, weighted by its global work
/// (`local_work` as for slabs, summed over ranks, so every rank holds the same graph), edges to
/// the 3^D - 1 cells around it (across periodic faces too), weighted by the particles on both
/// ends (a cut
/// through full cells costs ghosts, a cut through empty ones costs nothing). Rank 0 calls METIS
/// with a fixed seed and broadcasts the map, so every rank holds the same one and the same
/// input gives the same partition on every run. Collective over `comm`.
template <int D>
Decomposition metis_decomposition(MPI_Comm comm, const CellGrid<D>& grid,
                                  const std::vector<Vec<D>>& local_positions,
                                  const std::vector<int>& local_work);

}  // namespace hybridsph
