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
// boxes of its local fluid (exact minima and maxima), exchanges with every rank whose fluid's
// cell box lies within one cell of its own the boxes of the cells they share or touch, and so
// knows the complete fluid boxes of its cells and of the cells around them. Walls do not move:
// the cells that hold one (of any rank) are mapped once, one bit per cell, and a wall adds the
// box {0} to its cell. Each rank tests every cell of its fluid's box that holds fluid against
// the 3^D cells around it, and one MIN reduction joins the ranks' verdicts; a pair of cells is
// tested by every rank that sees fluid in it, with the same merged boxes. A particle more than a
// few cells outside the grid (the watchdog's margin), a non-finite position, or a periodic axis
// (cells would wrap) answers "rebuild".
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
    /// The strides of a cell array over this box, x fastest, and cell c's index in it.
    std::array<std::int64_t, D> strides() const;
    std::int64_t index(const std::array<int, D>& c,
                       const std::array<std::int64_t, D>& stride) const;
  };
  /// Calls f(c, index in `region`) for every cell c of `part` (inside `region`), x fastest.
  template <class F>
  static void for_each_cell(const Cells& part, const Cells& region, F&& f);

  /// The fluid's displacement boxes in the cells around this rank's fluid (its cells grown by one),
  /// x fastest: 2 D int16 per cell, the minima and the maxima of the displacement components in
  /// units of skin / 4096, each rounded outwards and widened by one unit, so the test errs towards
  /// a rebuild (a displacement beyond 8 skins answers "rebuild"); kEmpty when the cell is empty.
  /// Integer minima and maxima merge exactly, so the merged boxes are the same for any
  /// decomposition. Released at the end of every test: 12 B per cell of the grid around the rank's
  /// fluid in 3D.
  void release();

  /// Whether x lies within margin_ cells of the grid, and its cell c.
  bool cell_of(const Vec<D>& x, std::array<int, D>& c) const;
  /// The cells holding a wall particle of any rank (walls do not move: mapped once, at the
  /// first test, one bit per cell of the grid and its margin; an OR over the ranks), and
  /// whether a wall lies outside that range (then every test answers "rebuild").
  void map_walls(MPI_Comm comm, const Particles<D>& p);
  /// Cell c's bit in walls_, or -1 outside the grid and its margin.
  std::int64_t wall_bit(const std::array<int, D>& c) const;

  const CellGrid<D>& grid_;
  std::array<int, D> margin_;
  std::vector<std::int16_t> boxes_;           ///< per cell of the box, merged over the ranks
  std::vector<std::int16_t> send_, receive_;  ///< exchange buffers
  std::vector<std::uint64_t> walls_;
  bool walls_mapped_ = false, walls_outside_ = false;
};

}  // namespace hybridsph
