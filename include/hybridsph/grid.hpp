// The uniform cell grid over the domain box: the one spatial index that the decomposition
// (cells -> ranks), the halo (cells next to another rank's cells) and the neighbour search
// share. Cell edges are at least the support radius, so all neighbours of a particle lie in
// its cell and the 3^D - 1 cells around it.
#pragma once

#include "hybridsph/vec.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

namespace hybridsph {

template <int D>
class CellGrid {
 public:
  CellGrid() = default;
  CellGrid(const Vec<D>& lo, const Vec<D>& hi, double min_edge, const std::array<bool, 3>& periodic)
      : lo_(lo), hi_(hi) {
    ncells_total_ = 1;
    for (int k = 0; k < D; ++k) {
      periodic_[k] = periodic[k];
      const double length = hi[k] - lo[k];
      if (!(length > 0)) throw std::invalid_argument("empty domain box");
      if (periodic[k] && length < min_edge)
        throw std::invalid_argument("a periodic axis is shorter than the support radius");
      n_[k] = std::max(1, static_cast<int>(std::floor(length / min_edge)));
      edge_[k] = length / n_[k];
      inv_edge_[k] = 1.0 / edge_[k];
      ncells_total_ *= n_[k];
    }
  }

  int n(int axis) const { return n_[axis]; }
  std::int64_t size() const { return ncells_total_; }
  double edge(int axis) const { return edge_[axis]; }
  const Vec<D>& lo() const { return lo_; }
  const Vec<D>& hi() const { return hi_; }
  double length(int axis) const { return hi_[axis] - lo_[axis]; }
  bool periodic(int axis) const { return periodic_[axis]; }

  /// Unclamped integer cell coordinate of x along `axis` (may lie outside [0, n)).
  int coord(const Vec<D>& x, int axis) const {
    return static_cast<int>(std::floor((x[axis] - lo_[axis]) * inv_edge_[axis]));
  }

  /// How far beyond the box, per axis, a position may lie and still count in the cells around
  /// it (set_reach(); by default 2^28 cells): reach_coord() clamps at it.
  void set_reach(const Vec<D>& reach) {
    for (int k = 0; k < D; ++k)
      reach_[k] = static_cast<int>(
          std::min(std::ceil(reach[k] * inv_edge_[k]) + 1.0, static_cast<double>(kMaxReach)));
  }
  /// The cell coordinate of x along `axis` as coord() within the reach of the box, and the
  /// outermost cell of the reach beyond it: a particle thrown far out in one step (a diverging
  /// run, which the watchdog stops at the end of that step) or a non-finite position (the low
  /// end) cannot widen a local cell box (LocalCellBox) past the reach, nor overflow the int.
  /// A particle there has no neighbour (every candidate's distance is tested).
  int reach_coord(const Vec<D>& x, int axis) const {
    const double c = std::floor((x[axis] - lo_[axis]) * inv_edge_[axis]);
    const double lo = -reach_[axis], hi = n_[axis] - 1.0 + reach_[axis];
    return static_cast<int>(c >= lo ? (c <= hi ? c : hi) : lo);  // NaN compares false: lo
  }

  /// The cell that owns position x: coordinates clamped into the grid, so that boundary
  /// particles outside the box and escaped fluid still belong to the edge cell.
  std::int64_t owning_cell(const Vec<D>& x) const {
    std::array<int, D> c;
    for (int k = 0; k < D; ++k) c[k] = std::clamp(coord(x, k), 0, n_[k] - 1);
    return linear(c);
  }

  std::int64_t linear(const std::array<int, D>& c) const {
    std::int64_t index = 0;
    for (int k = D - 1; k >= 0; --k) index = index * n_[k] + c[k];
    return index;
  }

  std::array<int, D> coords(std::int64_t index) const {
    std::array<int, D> c;
    for (int k = 0; k < D; ++k) {
      c[k] = static_cast<int>(index % n_[k]);
      index /= n_[k];
    }
    return c;
  }

  /// Moves x back into the box along periodic axes.
  void wrap(Vec<D>& x) const {
    for (int k = 0; k < D; ++k) {
      if (!periodic_[k]) continue;
      const double L = length(k);
      if (x[k] >= hi_[k]) x[k] -= L;
      if (x[k] < lo_[k]) x[k] += L;
    }
  }

 private:
  Vec<D> lo_ = Vec<D>::Zero(), hi_ = Vec<D>::Zero();
  std::array<int, D> n_{};
  std::array<double, D> edge_{}, inv_edge_{};
  std::array<bool, D> periodic_{};
  std::int64_t ncells_total_ = 0;
  static constexpr int kMaxReach = 1 << 28;
  std::array<int, D> reach_ = filled(kMaxReach);
  static std::array<int, D> filled(int v) {
    std::array<int, D> a;
    a.fill(v);
    return a;
  }
};

/// A box of the grid's cells around a set of positions (unclamped coordinates within the grid's
/// reach: ghosts, walls and periodic images lie outside the domain), with one empty layer on each
/// side so that the 3^D stencil around any position of the set stays inside it. Aligned with the
/// global grid, so cell membership is global. Scratch of one pass over a rank's particles (the
/// neighbour search, the near-wall flags).
template <int D>
class LocalCellBox {
 public:
  LocalCellBox(const CellGrid<D>& grid, const std::vector<Vec<D>>& x) : grid_(grid) {
    std::array<int, D> hi;
    lo_.fill(std::numeric_limits<int>::max());
    hi.fill(std::numeric_limits<int>::min());
    for (const auto& xi : x)
      for (int k = 0; k < D; ++k) {
        const int c = grid.reach_coord(xi, k);
        lo_[k] = std::min(lo_[k], c);
        hi[k] = std::max(hi[k], c);
      }
    for (int k = 0; k < D; ++k) {
      if (x.empty()) lo_[k] = hi[k] = 0;
      lo_[k] -= 1;
      dims_[k] = hi[k] - lo_[k] + 2;
      cells_ *= dims_[k];
    }
  }
  std::int64_t cells() const { return cells_; }
  /// The box's linear index of the cell holding x.
  std::int64_t key(const Vec<D>& x) const {
    std::int64_t key = 0;
    for (int k = D - 1; k >= 0; --k) key = key * dims_[k] + (grid_.reach_coord(x, k) - lo_[k]);
    return key;
  }
  /// The key offsets of the 3^D cells around a cell (itself included), in a fixed order.
  std::array<std::int64_t, D == 1 ? 3 : D == 2 ? 9 : 27> stencil() const {
    std::array<std::int64_t, D == 1 ? 3 : D == 2 ? 9 : 27> out;
    for (std::size_t s = 0; s < out.size(); ++s) {
      std::int64_t off = 0, stride = 1;
      int rest = static_cast<int>(s);
      for (int k = 0; k < D; ++k) {
        off += (rest % 3 - 1) * stride;
        stride *= dims_[k];
        rest /= 3;
      }
      out[s] = off;
    }
    return out;
  }

 private:
  const CellGrid<D>& grid_;
  std::array<int, D> lo_, dims_;
  std::int64_t cells_ = 1;
};

}  // namespace hybridsph
