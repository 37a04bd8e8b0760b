// When Verlet lists may be kept although some particle has moved more than half the skin:
// the relative-displacement criterion (issue 8; docs/benchmarks.md, "The relative criterion
// across ranks").
//
// The lists hold every pair within the support H when every pair (i, j) now closer than H was
// closer than H + s at the build (s the skin), i.e. when |d_i - d_j| <= s for every such pair,
// d the displacement since the build (0 for walls). The Verlet criterion bounds |d_i - d_j| by
// 2 max |d|. This one bounds it per pair of cells: a pair closer than H lies in the same or
// adjacent cells of the current positions (cells of edge >= H), and for i in cell C and j in
// C', |d_i - d_j| is at most the distance between the displacement boxes of C and C' (per axis
// max(hi_C - lo_C', hi_C' - lo_C)). So the lists hold when that distance is at most s for
// every two adjacent nonempty cells. In the flow of the 3D dam break the relative displacement
// of neighbours is 0.15-0.55 of the Verlet bound: the lists live longer.
//
// Rank independence: the decision is a function of the global state only. Each rank takes the
// boxes of its local particles (exact minima and maxima), exchanges with every rank whose cell
// box lies within one cell of its own the boxes of the cells they share or touch, and so knows
// the complete boxes of its cells and of the cells around them; it tests the pairs of cells
// with at least one of its own particles (half the stencil), and one MIN reduction joins the
// ranks' verdicts. A cell with particles of two ranks is tested by both, with the same merged
// boxes. A particle more than a few cells outside the grid (the watchdog's margin), a
// non-finite position, or a periodic axis (cells would wrap) answers "rebuild".
#pragma once

#include "hybridsph/grid.hpp"
#include "hybridsph/particles.hpp"

#include <mpi.h>

#include <array>
#include <cstdint>
#include <vector>

namespace hybridsph {

template <int D>
class RelativeListReuse {
 public:
  /// `margin`: how many cells beyond the grid, per axis, a particle may lie and still be
  /// binned (the watchdog's margin: farther out the run rebuilds anyway).
  RelativeListReuse(const CellGrid<D>& grid, const std::array<int, D>& margin)
      : grid_(grid), margin_(margin) {}

  /// Whether every pair of local or ghost particles within the support now is a candidate of
  /// the lists built at `x_build` (the local fluid's positions at the build, in local order;
  /// walls do not move), by the criterion above with skin `skin`. Collective over `comm`;
  /// every rank gets the same answer, whatever the decomposition.
  bool holds(MPI_Comm comm, const Particles<D>& p, const std::vector<Vec<D>>& x_build, double skin);

 private:
  /// An integer box of cells: lo[k] .. hi[k] inclusive; empty when lo[0] > hi[0].
  struct Cells {
    std::array<int, D> lo, hi;
    bool empty() const;
    std::int64_t size() const;
    Cells grown(int by) const;
    Cells meet(const Cells& o) const;
  };
  /// Calls f(c, index in `region`) for every cell c of `part` (inside `region`), x fastest.
  template <class F>
  static void for_each_cell(const Cells& part, const Cells& region, F&& f);

  /// The displacement boxes of the cells of box_, x fastest: 2 D int16 per cell, the minima
  /// and the maxima of the displacement components in units of skin / 4096, each rounded
  /// outwards and widened by one unit, so the test errs towards a rebuild (a displacement
  /// beyond 8 skins answers "rebuild"); kEmpty when the cell is empty. Integer minima and
  /// maxima merge exactly, so the merged boxes are the same for any decomposition. Released at
  /// the end of every test: 12 B per cell of the grid around the rank's particles in 3D.
  void release();

  const CellGrid<D>& grid_;
  std::array<int, D> margin_;
  Cells box_{};                      ///< the cells around this rank's particles (grown by 1)
  std::vector<std::int16_t> boxes_;  ///< per cell of box_, merged over the ranks
  std::vector<std::int16_t> send_, receive_;  ///< exchange buffers
};

}  // namespace hybridsph
