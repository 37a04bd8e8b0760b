// Neighbour lists from a cell grid (Teschner et al. 2003's uniform grid), reused across steps
// as Verlet lists (Verlet 1967) with a skin.
//
// Two levels:
//  * candidates (build()): for every local particle that gets a list, all particles (local or
//    ghost) closer than `radius` = support + skin at the positions of the build. Built only
//    when some particle has moved more than half the skin since (the stepper decides, the same
//    step on every rank);
//  * pairs (select()): every step, the candidates closer than the support at the current
//    positions, in the candidates' order, with W and dW/dr / r cached per pair when a phase
//    reuses them. offset/index/w/g/for_each describe these pairs.
// A pair that is within the support now was within support + skin at the build (each partner
// moved at most skin / 2), so the pairs are exactly those a fresh search would find.
//
// Determinism: each particle's candidates are listed in an order that depends only on
// positions and global ids — stencil cells in a fixed order, and within a cell by global
// id — never on storage order or on which rank holds a particle; select() keeps that order.
// Sums over a list are therefore bitwise the same for any rank count, provided every rank
// rebuilds at the same steps.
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
  /// Candidates: for every local particle (walls only with `wall_lists`), all particles closer
  /// than `radius`, excluding itself. `grid` gives the cell alignment and edge (>= radius).
  /// Remembers the local positions for displacement(). Call select() before reading pairs.
  void build(const Particles<D>& particles, const CellGrid<D>& grid, double radius,
             bool wall_lists);

  /// The pairs of this step: the candidates closer than the kernel's support at the current
  /// positions, with W(r) cached when `cache_w` and dW/dr / r when `cache_g`.
  void select(const Particles<D>& particles, const SmoothingKernel<D>& kernel, bool cache_w,
              bool cache_g);

  /// Largest distance a local particle has moved since the last build() (this rank only).
  double displacement(const Particles<D>& particles) const;
  /// The local positions the last build() remembered (a checkpoint saves them: a restart
  /// rebuilds the lists from them, as the uninterrupted run built them).
  const std::vector<Vec<D>>& build_positions() const { return x_build_; }

  /// One-shot search (candidates = pairs): every local particle's neighbours within `radius`,
  /// no kernel values.
  void build(const Particles<D>& particles, const CellGrid<D>& grid, double radius);

  /// One-shot search within the kernel's support with W and dW/dr / r cached per pair, for
  /// every local particle (walls included).
  void build(const Particles<D>& particles, const CellGrid<D>& grid,
             const SmoothingKernel<D>& kernel);

  /// Pair k = offset(i) .. offset(i + 1) - 1 of particle i: neighbour index(k), and with the
  /// kernel cache, w(k) = W(r) and g(k) = dW/dr / r, so grad_i W = g(k) * (x_i - x_j).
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
  std::size_t total_pairs() const { return offsets_.empty() ? 0 : offsets_.back(); }
  std::size_t total_candidates() const { return cand_index_.size(); }
  bool cached_w() const { return cached_w_; }
  bool cached_g() const { return cached_g_; }

 private:
  // Candidates (Verlet lists) and the local positions at their build.
  std::vector<std::size_t> cand_offsets_;
  std::vector<std::uint32_t> cand_index_;
  std::vector<Vec<D>> x_build_;
  double radius_ = 0.0;
  // The pairs of this step (the arrays hold a little more than offsets_.back()).
  std::vector<std::size_t> offsets_;
  std::vector<std::uint32_t> index_;
  std::vector<double> w_, g_;
  std::vector<double> r2_, w_scratch_;  ///< one particle's r^2 and (uncached) W
  bool cached_w_ = false, cached_g_ = false;
  // Scratch kept between builds to avoid reallocations.
  std::vector<std::int64_t> key_;
  std::vector<std::uint32_t> order_;
  std::vector<std::size_t> cell_start_, fill_;
};

}  // namespace hybridsph
