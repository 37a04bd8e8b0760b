// Neighbour lists from a cell grid (Teschner et al. 2003's uniform grid).
//
// Determinism: each particle's neighbours are listed in an order that depends only on
// positions and global ids — stencil cells in a fixed order, and within a cell by global
// id — never on storage order or on which rank holds a particle. Sums over this list are
// therefore bitwise the same for any rank count.
#pragma once

#include "hybridsph/grid.hpp"
#include "hybridsph/kernel.hpp"
#include "hybridsph/particles.hpp"

#include <cstdint>
#include <vector>

namespace hybridsph {

template <int D>
class NeighbourList {
 public:
  /// Lists, for every local particle, all particles (local or ghost) closer than `radius`,
  /// excluding itself. `grid` gives the cell alignment and edge (>= radius).
  void build(const Particles<D>& particles, const CellGrid<D>& grid, double radius);

  /// Same, and caches per pair the kernel W(r) and dW/dr / r at the current positions (every
  /// phase that runs before positions change reuses them instead of re-evaluating the kernel).
  void build(const Particles<D>& particles, const CellGrid<D>& grid,
             const SmoothingKernel<D>& kernel);

  /// Pair k = offset(i) .. offset(i + 1) - 1 of particle i: neighbour index(k), and with the
  /// kernel-caching build, w(k) = W(r) and g(k) = dW/dr / r, so grad_i W = g(k) * (x_i - x_j).
  std::size_t offset(std::size_t i) const { return offsets_[i]; }
  std::uint32_t index(std::size_t k) const { return index_[k]; }
  double w(std::size_t k) const { return w_[k]; }
  double g(std::size_t k) const { return g_[k]; }

  /// Calls f(j, k) for every pair k of particle i (neighbour j), in list order: the one pair
  /// loop of the code, so that sums keep the order the determinism rule needs.
  template <class F>
  void for_each(std::size_t i, F&& f) const {
    const std::size_t end = offsets_[i + 1];
    for (std::size_t k = offsets_[i]; k < end; ++k) f(index_[k], k);
  }

  std::size_t size() const { return offsets_.empty() ? 0 : offsets_.size() - 1; }
  std::size_t count(std::size_t i) const { return offsets_[i + 1] - offsets_[i]; }
  std::size_t total_pairs() const { return index_.size(); }

 private:
  std::vector<std::size_t> offsets_;
  std::vector<std::uint32_t> index_;
  std::vector<double> w_, g_, r2_;
  // Scratch kept between builds to avoid reallocations.
  std::vector<std::int64_t> key_;
  std::vector<std::uint32_t> order_;
  std::vector<std::size_t> cell_start_;
};

}  // namespace hybridsph
