#include "hybridsph/neighbours.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace hybridsph {

template <int D>
void NeighbourList<D>::build(const Particles<D>& particles, const CellGrid<D>& grid, double radius,
                             bool wall_lists) {
  const std::size_t n = particles.size();
  const double r2max = radius * radius;

  // A local box of cells around everything this rank holds (ghosts and periodic images lie
  // outside the domain), aligned with the global grid so that cell membership is global.
  std::array<int, D> lo, dims;
  lo.fill(std::numeric_limits<int>::max());
  std::array<int, D> hi;
  hi.fill(std::numeric_limits<int>::min());
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < D; ++k) {
      const int c = grid.coord(particles.x[i], k);
      lo[k] = std::min(lo[k], c);
      hi[k] = std::max(hi[k], c);
    }
  std::int64_t ncells = 1;
  for (int k = 0; k < D; ++k) {
    if (n == 0) lo[k] = hi[k] = 0;
    lo[k] -= 1;  // one empty layer on each side: the stencil never leaves the box
    dims[k] = hi[k] - lo[k] + 2;
    ncells *= dims[k];
  }
  auto key_of = [&](const Vec<D>& x) {
    std::int64_t key = 0;
    for (int k = D - 1; k >= 0; --k) key = key * dims[k] + (grid.coord(x, k) - lo[k]);
    return key;
  };

  // Counting sort by cell, then by global id within each cell (cells hold a handful of
  // particles): the order the determinism rule needs, in O(n).
  key_.resize(n);
  for (std::size_t i = 0; i < n; ++i) key_[i] = key_of(particles.x[i]);
  cell_start_.assign(static_cast<std::size_t>(ncells) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++cell_start_[static_cast<std::size_t>(key_[i]) + 1];
  for (std::size_t c = 0; c < static_cast<std::size_t>(ncells); ++c)
    cell_start_[c + 1] += cell_start_[c];
  order_.resize(n);
  fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    order_[fill_[static_cast<std::size_t>(key_[i])]++] = static_cast<std::uint32_t>(i);
  auto by_id = [&](std::uint32_t a, std::uint32_t b) {
    if (particles.id[a] != particles.id[b]) return particles.id[a] < particles.id[b];
    return particles.kind[a] < particles.kind[b];  // fluid and wall ids are separate ranges
  };
  for (std::size_t c = 0; c < static_cast<std::size_t>(ncells); ++c)
    if (cell_start_[c + 1] - cell_start_[c] > 1)
      std::sort(order_.begin() + static_cast<std::ptrdiff_t>(cell_start_[c]),
                order_.begin() + static_cast<std::ptrdiff_t>(cell_start_[c + 1]), by_id);
  // Positions in cell order: the inner loop below reads them contiguously.
  std::vector<Vec<D>> xs(n);
  for (std::size_t s = 0; s < n; ++s) xs[s] = particles.x[order_[s]];

  // Stencil offsets in a fixed order.
  std::array<std::int64_t, D == 1 ? 3 : D == 2 ? 9 : 27> stencil;
  for (std::size_t s = 0; s < stencil.size(); ++s) {
    std::int64_t off = 0, stride = 1;
    int rest = static_cast<int>(s);
    for (int k = 0; k < D; ++k) {
      off += (rest % 3 - 1) * stride;
      stride *= dims[k];
      rest /= 3;
    }
    stencil[s] = off;
  }

  // Two passes, count then fill, so that the candidates take exactly their size (no growth
  // by doubling, whose slack and reallocation copies would set the peak memory).
  const std::size_t nlocal = particles.n_local;
  cand_offsets_.assign(nlocal + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      for (std::size_t i = 0; i < nlocal; ++i) cand_offsets_[i + 1] += cand_offsets_[i];
      cand_index_.clear();
      cand_index_.shrink_to_fit();
      cand_index_.resize(cand_offsets_[nlocal]);
    }
    for (std::size_t i = 0; i < nlocal; ++i) {
      if (!wall_lists && particles.kind[i] != Kind::Fluid) continue;
      const Vec<D> xi = particles.x[i];
      std::size_t out = pass == 1 ? cand_offsets_[i] : 0;
      for (const std::int64_t off : stencil) {
        const auto c = static_cast<std::size_t>(key_[i] + off);
        for (std::size_t s = cell_start_[c]; s < cell_start_[c + 1]; ++s) {
          const std::uint32_t j = order_[s];
          if ((xs[s] - xi).squaredNorm() < r2max && j != i) {
            if (pass == 1) cand_index_[out] = j;
            ++out;
          }
        }
      }
      if (pass == 0) cand_offsets_[i + 1] = out;
    }
  }
  x_build_.assign(particles.x.begin(), particles.x.begin() + static_cast<std::ptrdiff_t>(nlocal));
  offsets_.assign(nlocal + 1, 0);
  radius_ = radius;
  cached_w_ = cached_g_ = false;
}

template <int D>
void NeighbourList<D>::select(const Particles<D>& particles, const SmoothingKernel<D>& kernel,
                              bool cache_w, bool cache_g) {
  const std::size_t nlocal = cand_offsets_.size() - 1;
  const double H = kernel.support();
  const double H2 = H * H;
  const Vec<D>* x = particles.x.data();
  const std::uint32_t* cand = cand_index_.data();
  const bool cache = cache_w || cache_g;
  // The pairs take their own size plus a little: each array grows (by an eighth) only when
  // the candidates of the next particle might not fit. Without the w cache, W is computed
  // into a scratch array.
  auto room = [&](std::vector<double>& v, std::size_t need) {
    if (v.size() < need) v.resize(need + need / 8 + 64);
  };
  // First guess: the candidates' share inside the support, (H / radius)^D, plus a little.
  const std::size_t guess = static_cast<std::size_t>(
      1.05 * static_cast<double>(cand_index_.size()) * std::pow(std::min(1.0, H / radius_), D));
  if (index_.size() < guess) index_.resize(guess);
  if (cache_g) room(g_, guess);
  if (cache_w) room(w_, guess);
  std::size_t out = 0;
  offsets_[0] = 0;
  for (std::size_t i = 0; i < nlocal; ++i) {
    const std::size_t begin = cand_offsets_[i], end = cand_offsets_[i + 1];
    const std::size_t start = out;
    if (index_.size() < out + (end - begin))
      index_.resize(out + (end - begin) + (out + (end - begin)) / 8 + 64);
    std::uint32_t* out_index = index_.data();
    const Vec<D> xi = x[i];
    // Branch-free compaction: every candidate is written, the count advances only for pairs
    // inside the support.
    if (cache) {
      r2_.resize(std::max(r2_.size(), end - begin));
      double* r2 = r2_.data();
      for (std::size_t k = begin; k < end; ++k) {
        const std::uint32_t j = cand[k];
        const double d2 = (x[j] - xi).squaredNorm();
        out_index[out] = j;
        r2[out - start] = d2;
        out += d2 < H2 ? 1 : 0;
      }
      room(g_, out);
      if (cache_w) room(w_, out);
      w_scratch_.resize(std::max(w_scratch_.size(), out - start));
      kernel.values(r2, cache_w ? w_.data() + start : w_scratch_.data(), g_.data() + start,
                    out - start);
    } else {
      for (std::size_t k = begin; k < end; ++k) {
        const std::uint32_t j = cand[k];
        out_index[out] = j;
        out += (x[j] - xi).squaredNorm() < H2 ? 1 : 0;
      }
    }
    offsets_[i + 1] = out;
  }
  cached_w_ = cache_w;
  cached_g_ = cache_g;
}

template <int D>
double NeighbourList<D>::displacement(const Particles<D>& particles) const {
  double d2 = 0.0;
  for (std::size_t i = 0; i < x_build_.size(); ++i)
    d2 = std::max(d2, (particles.x[i] - x_build_[i]).squaredNorm());
  return std::sqrt(d2);
}

template <int D>
void NeighbourList<D>::build(const Particles<D>& particles, const CellGrid<D>& grid,
                             double radius) {
  build(particles, grid, radius, /*wall_lists=*/true);
  index_ = cand_index_;
  offsets_ = cand_offsets_;
}

template <int D>
void NeighbourList<D>::build(const Particles<D>& particles, const CellGrid<D>& grid,
                             const SmoothingKernel<D>& kernel) {
  build(particles, grid, kernel.support(), /*wall_lists=*/true);
  select(particles, kernel, /*cache_w=*/true, /*cache_g=*/true);
}

template class NeighbourList<1>;
template class NeighbourList<2>;
template class NeighbourList<3>;

}  // namespace hybridsph
