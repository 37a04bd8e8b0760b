#include "hybridsph/neighbours.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <type_traits>

namespace hybridsph {

namespace {

/// Grows `v` to `n` elements with capacity exactly n when it must reallocate (resize() alone
/// would at least double the capacity). The contents are not kept: every caller rewrites
/// them, and a reserve() would copy the old array into the new one with both alive at once
/// (measured with valgrind massif: that copy of a pair array, 4.6 MB, was the peak of the 3D
/// dam break, docs/benchmarks.md).
template <class T>
void grow_to(std::vector<T>& v, std::size_t n) {
  if (v.size() >= n) return;
  if (v.capacity() < n) {
    std::vector<T>().swap(v);
    v.reserve(n);
  }
  v.resize(n);
}

template <class T>
void release(std::vector<T>& v) {
  std::vector<T>().swap(v);
}

template <class T>
std::size_t capacity_bytes(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}

// Candidate code (see neighbours.hpp): each candidate as the int16 step from the previous one
// (from the particle itself for the first), or, when the step does not fit, kEscape and the
// index as two 16-bit halves. A step is never 0 (the candidates are distinct and exclude the
// particle), so kEscape is free.
constexpr std::int16_t kEscape = std::numeric_limits<std::int16_t>::min();

/// Whether candidate j after `prev` is coded as one step word (else: escape and two halves).
inline bool short_step(std::int64_t prev, std::uint32_t j) {
  const std::int64_t step = static_cast<std::int64_t>(j) - prev;
  return step > kEscape && step <= std::numeric_limits<std::int16_t>::max();
}

/// Code words of candidate j after `prev`.
inline std::size_t code_words(std::int64_t prev, std::uint32_t j) {
  return short_step(prev, j) ? 1 : 3;
}

/// Writes candidate j after `prev` at `out`; returns the words written.
inline std::size_t encode(std::int64_t prev, std::uint32_t j, std::int16_t* out) {
  if (short_step(prev, j)) {
    const std::int64_t step = static_cast<std::int64_t>(j) - prev;
    out[0] = static_cast<std::int16_t>(step);
    return 1;
  }
  out[0] = kEscape;
  out[1] = static_cast<std::int16_t>(static_cast<std::uint16_t>(j & 0xffffu));
  out[2] = static_cast<std::int16_t>(static_cast<std::uint16_t>(j >> 16));
  return 3;
}

/// Calls f(j) for every candidate coded in [begin, end) of particle i, in order.
template <class F>
inline void decode(std::size_t i, const std::int16_t* code, std::size_t begin, std::size_t end,
                   F&& f) {
  std::int64_t j = static_cast<std::int64_t>(i);
  for (std::size_t k = begin; k < end;) {
    const std::int16_t c = code[k++];
    if (c != kEscape) {
      j += c;
    } else {
      j = static_cast<std::int64_t>(static_cast<std::uint16_t>(code[k])) |
          (static_cast<std::int64_t>(static_cast<std::uint16_t>(code[k + 1])) << 16);
      k += 2;
    }
    f(static_cast<std::uint32_t>(j));
  }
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
  release(index_);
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
  std::vector<std::uint32_t> key(n);
  for (std::size_t i = 0; i < n; ++i) key[i] = static_cast<std::uint32_t>(box.key(particles.x[i]));
  std::vector<std::uint32_t> cell_start(static_cast<std::size_t>(ncells) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++cell_start[static_cast<std::size_t>(key[i]) + 1];
  for (std::size_t c = 0; c < static_cast<std::size_t>(ncells); ++c)
    cell_start[c + 1] += cell_start[c];
  std::vector<std::uint32_t> order(n);
  {
    std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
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
  // Positions in cell order: the inner loop below reads them contiguously.
  std::vector<Vec<D>> xs(n);
  for (std::size_t s = 0; s < n; ++s) xs[s] = particles.x[order[s]];

  // Stencil offsets in a fixed order: x fastest, so each row of D == 1 ? 1 : 3^(D-1) rows
  // is three consecutive cells, one contiguous run of `order` (the same candidates in the
  // same order as cell by cell).
  const auto stencil = box.stencil();
  constexpr std::size_t kRows = stencil.size() / 3;
  // Kinds in cell order too, and the fluid particles before each: a wall that lists its fluid
  // partners only tests them per candidate, and skips every row without fluid (most walls
  // are far from the fluid: they search nothing).
  std::vector<std::uint8_t> fluid_s;
  std::vector<std::uint32_t> fluid_before;
  if (walls == WallLists::FluidPartners) {
    fluid_s.resize(n);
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
  std::vector<std::uint32_t> found_j(kRows * widest + 1);

  const std::size_t nlocal = particles.n_local;
  release(cand_code_);
  std::vector<std::uint32_t>(nlocal + 1, 0).swap(cand_offsets_);
  // Particle i's candidates, in stencil order, into found_j; returns their count. Branch-free
  // compaction: every particle of the stencil is written, the count advances for candidates
  // only (about one in six is one: a test that way mispredicts too often to branch on).
  auto search = [&](std::size_t i) -> std::size_t {
    const Vec<D> xi = particles.x[i];
    std::size_t found = 0;
    auto rows = [&](auto fluid_only) {
      for (std::size_t row = 0; row < kRows; ++row) {
        const auto c = static_cast<std::size_t>(key[i] + stencil[3 * row]);  // the row's first
        if (fluid_only && fluid_before[cell_start[c + 3]] == fluid_before[cell_start[c]]) continue;
        for (std::size_t s = cell_start[c]; s < cell_start[c + 3]; ++s) {
          const std::uint32_t j = order[s];
          found_j[found] = j;
          std::size_t keep = static_cast<std::size_t>((xs[s] - xi).squaredNorm() < r2max) &
                             static_cast<std::size_t>(j != i);
          if constexpr (fluid_only) keep &= fluid_s[s];
          found += keep;
        }
      }
    };
    if (particles.kind[i] != Kind::Fluid && walls == WallLists::FluidPartners)
      rows(std::true_type{});
    else
      rows(std::false_type{});
    return found;
  };
  auto listed = [&](std::size_t i) {
    return particles.kind[i] == Kind::Fluid || walls != WallLists::None;
  };

  // The code words of the `found` candidates of particle i in found_j.
  auto words_of = [&](std::size_t i, std::size_t found) {
    std::size_t words = 0;
    std::int64_t prev = static_cast<std::int64_t>(i);
    for (std::size_t k = 0; k < found; ++k) {
      words += code_words(prev, found_j[k]);
      prev = found_j[k];
    }
    return words;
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
      if (out + 3 * found > words && out + words_of(i, found) > words) return false;
      std::int64_t prev = static_cast<std::int64_t>(i);
      for (std::size_t k = 0; k < found; ++k) {
        out += encode(prev, found_j[k], cand_code_.data() + out);
        prev = found_j[k];
      }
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
      if (listed(i)) words += words_of(i, search(i));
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
  std::vector<std::uint32_t>(nlocal + 1, 0).swap(offsets_);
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

  // The pairs' arrays are sized from the last step's count plus 1/32; a step that needs more
  // counts its pairs exactly and reallocates before filling (never a copy of a full array
  // next to its grown copy: that would set the peak memory).
  auto size_for = [&](std::size_t pairs) {
    const std::size_t n = std::min(total, pairs + pairs / 32 + 256);
    // The compaction below writes every candidate of a particle before it keeps the pairs.
    grow_to(index_, n + most);
    if (cache_g) grow_to(g_, n);
    if (cache_w) grow_to(w_, n);
  };
  auto count_exact = [&] {
    std::size_t pairs = 0;
    for (std::size_t i = 0; i < nlocal; ++i) {
      const Vec<D> xi = x[i];
      decode(i, code, cand_offsets_[i], cand_offsets_[i + 1],
             [&](std::uint32_t j) { pairs += (x[j] - xi).squaredNorm() < H2 ? 1 : 0; });
    }
    return pairs;
  };
  if (last_pairs_ == 0 && index_.empty()) last_pairs_ = count_exact();  // a run's first
  size_for(last_pairs_);

  // Returns false (and stops) when the arrays are too short for this step's pairs.
  auto fill = [&]() -> bool {
    std::size_t out = 0;
    offsets_[0] = 0;
    std::uint32_t* out_index = index_.data();
    for (std::size_t i = 0; i < nlocal; ++i) {
      const std::size_t begin = cand_offsets_[i], end = cand_offsets_[i + 1];
      const std::size_t start = out;
      // i's candidates: at most its code words and at most the fullest list's.
      if (index_.size() < out + std::min(end - begin, most)) return false;
      const Vec<D> xi = x[i];
      // Branch-free compaction: every candidate is written, the count advances only for
      // pairs inside the support.
      if (cache) {
        double* r2 = r2_.data();
        decode(i, code, begin, end, [&](std::uint32_t j) {
          const double d2 = (x[j] - xi).squaredNorm();
          out_index[out] = j;
          r2[out - start] = d2;
          out += d2 < H2 ? 1 : 0;
        });
        const std::size_t m = out - start;
        if ((cache_g && g_.size() < out) || (cache_w && w_.size() < out)) return false;
        kernel.values(r2, w_scratch_.data(), g_scratch_.data(), m);
        if (cache_g) {
          PairReal* gk = g_.data() + start;
          for (std::size_t k = 0; k < m; ++k) gk[k] = static_cast<PairReal>(g_scratch_[k]);
        }
        if (cache_w) {
          PairReal* wk = w_.data() + start;
          for (std::size_t k = 0; k < m; ++k) wk[k] = static_cast<PairReal>(w_scratch_[k]);
        }
        if (sum_density) {
          double sum = masses[i] * w0;
          for (std::size_t k = 0; k < m; ++k)
            sum += masses[out_index[start + k]] *
                   static_cast<double>(static_cast<PairReal>(w_scratch_[k]));
          rho[i] = sum;
        }
      } else {
        decode(i, code, begin, end, [&](std::uint32_t j) {
          out_index[out] = j;
          out += (x[j] - xi).squaredNorm() < H2 ? 1 : 0;
        });
      }
      offsets_[i + 1] = static_cast<std::uint32_t>(out);
    }
    last_pairs_ = out;
    return true;
  };
  if (!fill()) {
    const std::size_t pairs = count_exact();
    release(index_);
    release(w_);
    release(g_);
    size_for(pairs);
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
  release(index_);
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
         capacity_bytes(offsets_) + capacity_bytes(index_) + capacity_bytes(w_) +
         capacity_bytes(g_) + capacity_bytes(r2_) + capacity_bytes(w_scratch_) +
         capacity_bytes(g_scratch_);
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
  std::vector<std::uint32_t>(n_candidates_).swap(index_);
  offsets_[0] = 0;
  for (std::size_t i = 0, out = 0; i + 1 < cand_offsets_.size(); ++i) {
    decode(i, cand_code_.data(), cand_offsets_[i], cand_offsets_[i + 1],
           [&](std::uint32_t j) { index_[out++] = j; });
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
