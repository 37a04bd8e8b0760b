// The scene's lattice (issue 10): one square/cubic or hexagonal/FCC lattice per spacing,
// anchored to the domain, on which every fluid block and obstacle is placed, so that blocks
// meet without gaps or overlaps at any size.
#pragma once

#include "hybridsph/case.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace hybridsph::geometry {

/// A lattice of number density 1 / dx^D as a conventional cell (edges `cell`) with a basis
/// (fractions of the cell), and its nearest-neighbour distance.
struct LatticeCell {
  Real3 cell{1, 1, 1};
  std::vector<Real3> basis;
  double nearest = 1.0;
  /// How far the first site lies inside a face of the domain: nearest - dx/2, so that it is one
  /// nearest distance from a boundary particle dx/2 behind the face (cubic: dx/2, the cell
  /// centres).
  double inset = 0.5;
};

inline LatticeCell lattice_cell(int dim, LatticeKind kind, double dx) {
  LatticeCell L;
  if (kind == LatticeKind::Cubic || dim == 1) {
    L.cell = {dx, dx, dx};
    L.basis = {{0, 0, 0}};
    L.nearest = dx;
  } else if (dim == 2) {  // hexagonal: area sqrt(3)/2 a^2 per particle
    const double a = dx * std::sqrt(2.0 / std::sqrt(3.0));
    L.cell = {a, std::sqrt(3.0) * a, dx};
    L.basis = {{0, 0, 0}, {0.5, 0.5, 0}};
    L.nearest = a;
  } else {  // FCC: 4 particles per cubic cell of edge 4^(1/3) dx
    const double c = std::cbrt(4.0) * dx;
    L.cell = {c, c, c};
    L.basis = {{0, 0, 0}, {0, 0.5, 0.5}, {0.5, 0, 0.5}, {0.5, 0.5, 0}};
    L.nearest = c / std::sqrt(2.0);
  }
  L.inset = L.nearest - 0.5 * dx;
  return L;
}

/// Calls fn(x) for every site origin + (idx + basis) * cell (idx integer, any sign) that lies in
/// the closed box `region` (up to `tol`), in a fixed order (z, then y, then x, then the basis).
/// `origin` is the domain's low corner moved `inset` inwards: the same sites whatever the region.
template <class F>
void for_each_site(int dim, const LatticeCell& L, const Real3& origin, const Box& region,
                   double tol, F&& fn) {
  std::array<std::int64_t, 3> first{0, 0, 0}, last{0, 0, 0};
  for (int k = 0; k < dim; ++k) {
    if (!(region.hi[k] + tol >= region.lo[k] - tol)) return;
    first[k] = static_cast<std::int64_t>(std::floor((region.lo[k] - origin[k]) / L.cell[k])) - 1;
    last[k] = static_cast<std::int64_t>(std::ceil((region.hi[k] - origin[k]) / L.cell[k])) + 1;
  }
  Real3 x{0, 0, 0};
  for (std::int64_t c = first[2]; c <= last[2]; ++c)
    for (std::int64_t b = first[1]; b <= last[1]; ++b)
      for (std::int64_t a = first[0]; a <= last[0]; ++a)
        for (const Real3& site : L.basis) {
          const std::array<std::int64_t, 3> idx{a, b, c};
          bool inside = true;
          for (int k = 0; k < dim; ++k) {
            x[k] = origin[k] + (static_cast<double>(idx[k]) + site[k]) * L.cell[k];
            inside = inside && x[k] >= region.lo[k] - tol && x[k] <= region.hi[k] + tol;
          }
          if (inside) fn(x);
        }
}

/// The number of sites for_each_site would visit, bounded above by the region's volume over
/// the volume per site (for refusing huge enumerations before they start).
inline double sites_in(int dim, const Box& region, double dx) {
  double n = 1.0;
  for (int k = 0; k < dim; ++k) n *= std::max(0.0, region.hi[k] - region.lo[k]) / dx + 2.0;
  return n;
}

}  // namespace hybridsph::geometry
