#include "hybridsph/neighbours.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <type_traits>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace hybridsph {

namespace {

/// Grows `v` to `n` elements with capacity exactly n when it must reallocate (resize() alone
/// would at least double the capacity). The contents are not kept: every caller rewrites
/// them, and a reserve() would copy the old array into the new one with both alive at once
/// (measured with valgrind massif: that copy of a pair array, 4.6 MB, was the peak of the 3D
/// dam break, docs/benchmarks.md).
template <class V>
void grow_to(V& v, std::size_t n) {
  if (v.size() >= n) return;
  if (v.capacity() < n) {
    V().swap(v);
    v.reserve(n);
  }
  v.resize(n);
}

template <class V>
void release(V& v) {
  V().swap(v);
}

template <class V>
std::size_t capacity_bytes(const V& v) {
  return v.capacity() * sizeof(typename V::value_type);
}

using list_code::decode;
using list_code::encode;

/// Rows of the candidate search read this many entries past their end (the AVX2 scan works
/// on groups of four): the cell-ordered arrays carry that much padding.
constexpr std::size_t kRowPad = 3;

#if defined(__AVX2__)
/// For each 4-bit mask, the byte shuffle that moves the selected 32-bit lanes to the front.
struct CompressTable {
  alignas(16) std::uint8_t control[16][16];
  constexpr CompressTable() : control{} {
    for (int m = 0; m < 16; ++m) {
      int pos = 0;
      for (int lane = 0; lane < 4; ++lane)
        if ((m >> lane) & 1) {
          for (int b = 0; b < 4; ++b)
            control[m][4 * pos + b] = static_cast<std::uint8_t>(4 * lane + b);
          ++pos;
        }
      for (int b = 4 * pos; b < 16; ++b) control[m][b] = 0x80;  // zero
    }
  }
};
constexpr CompressTable kCompress;
#endif

/// One row of the candidate search: writes to out, in row order, the index order[t] of every
/// particle t < width of the row (positions xs[k][t]; with `fluid`, fluid[t] set) closer than
/// sqrt(r2max) to xi, other than i; returns their count. The squared distance is summed over
/// the axes in Eigen's squaredNorm() order ((d0^2 + d1^2) + d2^2) and compared with `<`, so
/// both paths find bitwise the candidates a test on Vec<D> would. The arrays must hold kRowPad
/// entries past the row, and out room for width + kRowPad entries.
/// AVX2: four particles per test, the kept indices compressed with one byte shuffle (the
/// candidate search was 12-15 % of a DFSPH run on the 3D dam break, rebuilt about every other
/// step); otherwise one at a time, branch-free (about one in six is a candidate: a branch
/// would mispredict too often).
template <int D>
std::size_t scan_row(const std::array<const double*, D>& xs, const std::uint32_t* order,
                     const std::uint8_t* fluid, std::size_t width, const Vec<D>& xi,
                     std::uint32_t i, double r2max, std::uint32_t* out) {
  std::size_t found = 0;
#if defined(__AVX2__)
  const __m256d r2 = _mm256_set1_pd(r2max);
  __m256d c[D];
  for (int k = 0; k < D; ++k) c[k] = _mm256_set1_pd(xi[k]);
  const __m128i self = _mm_set1_epi32(static_cast<int>(i));
  for (std::size_t t = 0; t < width; t += 4) {
    const __m256d d0 = _mm256_sub_pd(_mm256_loadu_pd(xs[0] + t), c[0]);
    __m256d d2 = _mm256_mul_pd(d0, d0);
    for (int k = 1; k < D; ++k) {
      const __m256d dk = _mm256_sub_pd(_mm256_loadu_pd(xs[k] + t), c[k]);
      d2 = _mm256_add_pd(d2, _mm256_mul_pd(dk, dk));
    }
    int mask = _mm256_movemask_pd(_mm256_cmp_pd(d2, r2, _CMP_LT_OQ));
    const __m128i j = _mm_loadu_si128(reinterpret_cast<const __m128i*>(order + t));
    mask &= ~_mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(j, self)));
    if (fluid)
      for (int lane = 0; lane < 4; ++lane) mask &= ~((fluid[t + lane] ? 0 : 1) << lane);
    if (width - t < 4) mask &= (1 << (width - t)) - 1;
    const __m128i control =
        _mm_load_si128(reinterpret_cast<const __m128i*>(kCompress.control[mask]));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + found), _mm_shuffle_epi8(j, control));
    found += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(mask)));
  }
#else
  for (std::size_t t = 0; t < width; ++t) {
    const double d0 = xs[0][t] - xi[0];
    double d2 = d0 * d0;
    for (int k = 1; k < D; ++k) {
      const double dk = xs[k][t] - xi[k];
      d2 += dk * dk;
    }
    const std::uint32_t j = order[t];
    out[found] = j;
    std::size_t keep = static_cast<std::size_t>(d2 < r2max) & static_cast<std::size_t>(j != i);
    if (fluid) keep &= fluid[t];
    found += keep;
  }
#endif
  return found;
}

}  // namespace

template <int D>
void NeighbourList<D>::build(const Particles<D>& particles, const CellGrid<D>& grid, double radius,
                             WallLists walls) {
  const std::size_t n = particles.size();
  const double r2max = radius * radius;
  // The last generation of pairs is not needed while the candidates are rebuilt (select()
  // sizes the next one from its count).
  if (!offsets_.empty()) last_pairs_ = offsets_.back();
  release(code_);
  release(w_);
  release(g_);

  // A local box of cells around everything this rank holds (ghosts and periodic images lie
  // outside the domain), aligned with the global grid so that cell membership is global.
  const LocalCellBox<D> box(grid, particles.x);
  const std::int64_t ncells = box.cells();

  // Counting sort by cell, then by global id within each cell (cells hold a handful of
  // particles): the order the determinism rule needs, in O(n). Scratch of this build only.
  // Cell keys in 32 bits (cell_start below has one 32-bit entry per cell anyway).
  if (ncells >= std::numeric_limits<std::uint32_t>::max())
    throw std::length_error("neighbour lists: more than 2^32 - 2 cells around one rank");
  HugeVector<std::uint32_t> key(n);
  for (std::size_t i = 0; i < n; ++i) key[i] = static_cast<std::uint32_t>(box.key(particles.x[i]));
  HugeVector<std::uint32_t> cell_start(static_cast<std::size_t>(ncells) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++cell_start[static_cast<std::size_t>(key[i]) + 1];
  for (std::size_t c = 0; c < static_cast<std::size_t>(ncells); ++c)
    cell_start[c + 1] += cell_start[c];
  HugeVector<std::uint32_t> order(n + kRowPad);
  {
    HugeVector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      order[fill[static_cast<std::size_t>(key[i])]++] = static_cast<std::uint32_t>(i);
  }
  auto by_id = [&](std::uint32_t a, std::uint32_t b) {
    if (particles.id[a] != particles.id[b]) return particles.id[a] < particles.id[b];
    return particles.kind[a] < particles.kind[b];  // fluid and wall ids are separate ranges
  };
  for (std::size_t c = 0; c < static_cast<std::size_t>(ncells); ++c)
    if (cell_start[c + 1] - cell_start[c] > 1)
      std::sort(order.begin() + static_cast<std::ptrdiff_t>(cell_start[c]),
                order.begin() + static_cast<std::ptrdiff_t>(cell_start[c + 1]), by_id);
  // Positions in cell order, one array per axis: the search reads them contiguously, four at
  // a time (scan_row()).
  std::array<HugeVector<double>, D> xs;
  std::array<const double*, D> xs_at;
  for (int k = 0; k < D; ++k) {
    xs[k].assign(n + kRowPad, 0.0);
    for (std::size_t s = 0; s < n; ++s) xs[k][s] = particles.x[order[s]][k];
    xs_at[k] = xs[k].data();
  }

  // Stencil offsets in a fixed order: x fastest, so each row of D == 1 ? 1 : 3^(D-1) rows
  // is three consecutive cells, one contiguous run of `order` (the same candidates in the
  // same order as cell by cell).
  const auto stencil = box.stencil();
  constexpr std::size_t kRows = stencil.size() / 3;
  // Kinds in cell order too, and the fluid particles before each: a wall that lists its fluid
  // partners only tests them per candidate, and skips every row without fluid (most walls
  // are far from the fluid: they search nothing).
  HugeVector<std::uint8_t> fluid_s;
  HugeVector<std::uint32_t> fluid_before;
  if (walls == WallLists::FluidPartners) {
    fluid_s.assign(n + kRowPad, 0);
    fluid_before.resize(n + 1);
    fluid_before[0] = 0;
    for (std::size_t s = 0; s < n; ++s) {
      fluid_s[s] = particles.kind[order[s]] == Kind::Fluid;
      fluid_before[s + 1] = fluid_before[s] + fluid_s[s];
    }
  }
  // One particle's candidates before coding: at most a stencil's particles.
  std::size_t widest = 0;
  for (std::size_t c = 0; c + 3 <= static_cast<std::size_t>(ncells); ++c)
    widest = std::max<std::size_t>(widest, cell_start[c + 3] - cell_start[c]);
  std::vector<std::uint32_t> found_j(kRows * widest + kRowPad + 1);

  const std::size_t nlocal = particles.n_local;
  release(cand_code_);
  HugeVector<std::uint32_t>(nlocal + 1, 0).swap(cand_offsets_);
  // Particle i's candidates, in stencil order, into found_j; returns their count.
  auto search = [&](std::size_t i) -> std::size_t {
    const Vec<D> xi = particles.x[i];
    const bool fluid_only = particles.kind[i] != Kind::Fluid && walls == WallLists::FluidPartners;
    std::size_t found = 0;
    for (std::size_t row = 0; row < kRows; ++row) {
      const auto c = static_cast<std::size_t>(key[i] + stencil[3 * row]);  // the row's first
      const std::size_t begin = cell_start[c], end = cell_start[c + 3];
      if (fluid_only && fluid_before[end] == fluid_before[begin]) continue;
      std::array<const double*, D> at;
      for (int k = 0; k < D; ++k) at[k] = xs_at[k] + begin;
      found += scan_row<D>(at, order.data() + begin, fluid_only ? fluid_s.data() + begin : nullptr,
                           end - begin, xi, static_cast<std::uint32_t>(i), r2max,
                           found_j.data() + found);
    }
    return found;
  };
  auto listed = [&](std::size_t i) {
    return particles.kind[i] == Kind::Fluid || walls != WallLists::None;
  };

  // The code words are written in one search, into an array sized from the last build's count
  // plus 1/32 (particles move little between builds). When that is too short, or at the
  // first build, a counting search sizes it exactly and a second search fills it: the
  // candidates take their size without growth by doubling, whose slack and reallocation copy
  // would set the peak memory.
  auto fill = [&](std::size_t words) -> bool {
    cand_code_.reserve(words);
    cand_code_.resize(words);
    std::size_t out = 0;
    n_candidates_ = 0;
    most_ = 0;
    for (std::size_t i = 0; i < nlocal; ++i) {
      cand_offsets_[i] = static_cast<std::uint32_t>(out);
      if (!listed(i)) continue;
      const std::size_t found = search(i);
      // At most 3 words per candidate: the exact count only when that bound does not fit.
      if (out + 3 * found > words && out + list_code::words(i, found_j.data(), found) > words)
        return false;
      out += encode(i, found_j.data(), found, cand_code_.data() + out);
      n_candidates_ += found;
      most_ = std::max(most_, found);
    }
    cand_offsets_[nlocal] = static_cast<std::uint32_t>(out);
    cand_code_.resize(out);
    return true;
  };
  auto count_words = [&] {
    std::size_t words = 0;
    for (std::size_t i = 0; i < nlocal; ++i)
      if (listed(i)) words += list_code::words(i, found_j.data(), search(i));
    return words;
  };
  auto check = [](std::size_t words) {
    if (words > std::numeric_limits<std::uint32_t>::max())
      throw std::length_error(
          "neighbour lists: more than 2^32 - 1 candidate words on one rank; use more ranks");
    return words;
  };
  const bool filled = last_words_ > 0 && fill(check(last_words_ + last_words_ / 32 + 256));
  if (!filled) {
    release(cand_code_);
    if (!fill(check(count_words())))
      throw std::logic_error("neighbour lists: the candidates outgrew their exact count");
  }
  last_words_ = cand_code_.size();
  // Build positions of the fluid only (walls do not move): 24 B less per wall particle.
  std::size_t moving = 0;
  for (std::size_t i = 0; i < nlocal; ++i) moving += particles.kind[i] == Kind::Fluid ? 1 : 0;
  if (x_build_.size() != moving) std::vector<Vec<D>>(moving).swap(x_build_);
  for (std::size_t i = 0, f = 0; i < nlocal; ++i)
    if (particles.kind[i] == Kind::Fluid) x_build_[f++] = particles.x[i];
  HugeVector<std::uint32_t>(nlocal + 1, 0).swap(offsets_);
  HugeVector<std::uint32_t>(nlocal + 1, 0).swap(code_offsets_);
  radius_ = radius;
  cached_w_ = cached_g_ = summed_density_ = false;
}

template <int D>
void NeighbourList<D>::select(const Particles<D>& particles, const SmoothingKernel<D>& kernel,
                              bool cache_w, bool cache_g, std::vector<double>* density) {
  const std::size_t nlocal = cand_offsets_.size() - 1;
  const double H = kernel.support();
  const double H2 = H * H;
  const Vec<D>* x = particles.x.data();
  const std::int16_t* code = cand_code_.data();
  const bool sum_density = density != nullptr;
  const bool cache = cache_w || cache_g || sum_density;  // kernel values are evaluated
  const double* masses = particles.m.data();
  const double w0 = kernel.W(0.0);
  if (sum_density && density->size() < nlocal)
    throw std::invalid_argument("neighbour lists: the density array is shorter than the lists");
  double* rho = sum_density ? density->data() : nullptr;
  const std::size_t total = n_candidates_;
  const std::size_t most = most_;  // the most candidates of one particle
  if (r2_.size() < most && cache) {
    r2_.resize(most);
    w_scratch_.resize(most);
    g_scratch_.resize(most);
  }

  // The pairs' arrays are sized from the last step's counts plus 1/32; a step that needs more
  // counts its pairs and code words exactly and reallocates before filling (never a copy of a
  // full array next to its grown copy: that would set the peak memory).
  struct Counts {
    std::size_t pairs, words;
  };
  auto size_for = [&](Counts c) {
    const std::size_t n = std::min(total, c.pairs + c.pairs / 32 + 256);
    grow_to(code_, std::min(3 * total, c.words + c.words / 32 + 256));
    if (cache_g) grow_to(g_, n);
    if (cache_w) grow_to(w_, n);
  };
  auto count_exact = [&] {
    Counts c{0, 0};
    for (std::size_t i = 0; i < nlocal; ++i) {
      const Vec<D> xi = x[i];
      std::int64_t prev = static_cast<std::int64_t>(i);
      decode(i, code, cand_offsets_[i], cand_offsets_[i + 1], [&](std::uint32_t j) {
        if ((x[j] - xi).squaredNorm() >= H2) return;
        ++c.pairs;
        c.words += list_code::words(prev, j);
        prev = j;
      });
    }
    return c;
  };
  if (last_pairs_ == 0 && code_.empty()) {  // a run's first
    const Counts c = count_exact();
    last_pairs_ = c.pairs;
    last_code_ = c.words;
  }
  size_for({last_pairs_, last_code_});
  if (found_.size() < most + 1) found_.resize(most + 1);

  // Returns false (and stops) when the arrays are too short for this step's pairs.
  auto fill = [&]() -> bool {
    std::size_t out = 0, words = 0;
    offsets_[0] = 0;
    code_offsets_[0] = 0;
    std::uint32_t* kept = found_.data();
    for (std::size_t i = 0; i < nlocal; ++i) {
      const std::size_t begin = cand_offsets_[i], end = cand_offsets_[i + 1];
      const Vec<D> xi = x[i];
      // Branch-free compaction into kept: every candidate is written, the count advances only
      // for pairs inside the support.
      std::size_t m = 0;
      if (cache) {
        double* r2 = r2_.data();
        decode(i, code, begin, end, [&](std::uint32_t j) {
          const double d2 = (x[j] - xi).squaredNorm();
          kept[m] = j;
          r2[m] = d2;
          m += d2 < H2 ? 1 : 0;
        });
        if ((cache_g && g_.size() < out + m) || (cache_w && w_.size() < out + m)) return false;
        kernel.values(r2, w_scratch_.data(), g_scratch_.data(), m);
        if (cache_g) {
          PairReal* gk = g_.data() + out;
          for (std::size_t k = 0; k < m; ++k) gk[k] = static_cast<PairReal>(g_scratch_[k]);
        }
        if (cache_w) {
          PairReal* wk = w_.data() + out;
          for (std::size_t k = 0; k < m; ++k) wk[k] = static_cast<PairReal>(w_scratch_[k]);
        }
        if (sum_density) {
          double sum = masses[i] * w0;
          for (std::size_t k = 0; k < m; ++k)
            sum += masses[kept[k]] * static_cast<double>(static_cast<PairReal>(w_scratch_[k]));
          rho[i] = sum;
        }
      } else {
        decode(i, code, begin, end, [&](std::uint32_t j) {
          kept[m] = j;
          m += (x[j] - xi).squaredNorm() < H2 ? 1 : 0;
        });
      }
      // At most 3 words per pair: the exact count only when that bound does not fit.
      if (words + 3 * m > code_.size() && words + list_code::words(i, kept, m) > code_.size())
        return false;
      words += encode(i, kept, m, code_.data() + words);
      out += m;
      if (words > std::numeric_limits<std::uint32_t>::max())
        throw std::length_error(
            "neighbour lists: more than 2^32 - 1 pair words on one rank; use more ranks");
      offsets_[i + 1] = static_cast<std::uint32_t>(out);
      code_offsets_[i + 1] = static_cast<std::uint32_t>(words);
    }
    last_pairs_ = out;
    last_code_ = words;
    return true;
  };
  if (!fill()) {
    const Counts c = count_exact();
    release(code_);
    release(w_);
    release(g_);
    size_for(c);
    if (!fill()) throw std::logic_error("neighbour lists: the pairs outgrew their exact count");
  }
  if (!cache_w) release(w_);
  if (!cache_g) release(g_);
  cached_w_ = cache_w;
  cached_g_ = cache_g;
  summed_density_ = sum_density;
}

template <int D>
void NeighbourList<D>::release_pairs() {
  release(code_);
  release(w_);
  release(g_);
}

template <int D>
void NeighbourList<D>::release_candidates() {
  release(cand_code_);
  release(cand_offsets_);
}

template <int D>
std::size_t NeighbourList<D>::bytes() const {
  return capacity_bytes(cand_offsets_) + capacity_bytes(cand_code_) + capacity_bytes(x_build_) +
         capacity_bytes(offsets_) + capacity_bytes(code_offsets_) + capacity_bytes(code_) +
         capacity_bytes(found_) + capacity_bytes(w_) + capacity_bytes(g_) + capacity_bytes(r2_) +
         capacity_bytes(w_scratch_) + capacity_bytes(g_scratch_);
}

template <int D>
double NeighbourList<D>::displacement(const Particles<D>& particles) const {
  double d2 = 0.0;
  for (std::size_t i = 0, f = 0; i < particles.n_local && f < x_build_.size(); ++i)
    if (particles.kind[i] == Kind::Fluid)
      d2 = std::max(d2, (particles.x[i] - x_build_[f++]).squaredNorm());
  return std::sqrt(d2);
}

template <int D>
void NeighbourList<D>::build(const Particles<D>& particles, const CellGrid<D>& grid,
                             double radius) {
  build(particles, grid, radius, WallLists::All);
  // The pairs are the candidates: their code, and the pair numbers counted from it.
  code_.assign(cand_code_.begin(), cand_code_.end());
  code_offsets_.assign(cand_offsets_.begin(), cand_offsets_.end());
  offsets_[0] = 0;
  for (std::size_t i = 0, out = 0; i + 1 < cand_offsets_.size(); ++i) {
    decode(i, cand_code_.data(), cand_offsets_[i], cand_offsets_[i + 1],
           [&](std::uint32_t) { ++out; });
    offsets_[i + 1] = static_cast<std::uint32_t>(out);
  }
}

template <int D>
void NeighbourList<D>::build(const Particles<D>& particles, const CellGrid<D>& grid,
                             const SmoothingKernel<D>& kernel) {
  build(particles, grid, kernel.support(), WallLists::All);
  select(particles, kernel, /*cache_w=*/true, /*cache_g=*/true);
}

template class NeighbourList<1>;
template class NeighbourList<2>;
template class NeighbourList<3>;

}  // namespace hybridsph
