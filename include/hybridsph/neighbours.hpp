// Neighbour lists from a cell grid (Teschner et al. 2003's uniform grid), reused across steps
// as Verlet lists (Verlet 1967) with a skin.
//
// Two levels:
//  * candidates (build()): for every local particle that gets a list, all particles (local or
//    ghost) closer than `radius` = support + skin at the positions of the build. Built only
//    when some particle has moved more than half the skin since and the relative criterion
//    (hybridsph/list_reuse.hpp) cannot keep them either (the stepper decides, the same step on
//    every rank);
//  * pairs (select()): every step, the candidates closer than the support at the current
//    positions, in the candidates' order, with W and dW/dr / r cached per pair when a phase
//    reuses them. offset/w/g/for_each describe these pairs. When the only reader of W
//    is the summation density, select() sums it instead, straight into the caller's array
//    (the particles' rho): no W per pair, and no copy of the density kept by the list.
// A pair that is within the support now was within support + skin at the build (each partner
// moved at most skin / 2, or the two moved apart by at most the skin), so the pairs are exactly
// those a fresh search would find.
//
// Determinism: each particle's candidates are listed in an order that depends only on
// positions and global ids — stencil cells in a fixed order, and within a cell by global
// id — never on storage order or on which rank holds a particle; select() keeps that order.
// Sums over a list are therefore bitwise the same for any rank count, provided every rank
// rebuilds at the same steps.
#pragma once

#include "hybridsph/grid.hpp"
#include "hybridsph/huge_pages.hpp"
#include "hybridsph/kernel.hpp"
#include "hybridsph/particles.hpp"

#include <cstdint>
#include <limits>
#include <vector>

namespace hybridsph {

/// The real type of the per-pair kernel cache (W and dW/dr / r). float unless the build sets
/// HYBRIDSPH_PAIR_DOUBLE (CMake option of that name): the values are computed in double and
/// rounded once when stored (relative error <= 2^-24), positions and every sum stay double.
/// Chosen by measurement (docs/benchmarks.md, "Float or double").
#ifdef HYBRIDSPH_PAIR_DOUBLE
using PairReal = double;
#else
using PairReal = float;
#endif

/// The code of a list of particle indices (the candidates and the pairs alike): each index as
/// the int16 step from the previous one (from the list's particle itself for the first), or,
/// when the step does not fit, kEscape and the index as two 16-bit halves. A step is never 0
/// (the entries are distinct and exclude the particle), so kEscape is free. Storage is sorted
/// by cell (Simulation::sort_by_cell), so most steps are small: ~2 B per entry instead of 4
/// (issue 8's memory target).
namespace list_code {

inline constexpr std::int16_t kEscape = std::numeric_limits<std::int16_t>::min();

/// Whether index j after `prev` is coded as one step word (else: escape and two halves).
inline bool short_step(std::int64_t prev, std::uint32_t j) {
  const std::int64_t step = static_cast<std::int64_t>(j) - prev;
  return step > kEscape && step <= std::numeric_limits<std::int16_t>::max();
}

/// Code words of index j after `prev`.
inline std::size_t words(std::int64_t prev, std::uint32_t j) {
  return short_step(prev, j) ? 1 : 3;
}

/// Writes index j after `prev` at `out`; returns the words written.
inline std::size_t encode(std::int64_t prev, std::uint32_t j, std::int16_t* out) {
  if (short_step(prev, j)) {
    out[0] = static_cast<std::int16_t>(static_cast<std::int64_t>(j) - prev);
    return 1;
  }
  out[0] = kEscape;
  out[1] = static_cast<std::int16_t>(static_cast<std::uint16_t>(j & 0xffffu));
  out[2] = static_cast<std::int16_t>(static_cast<std::uint16_t>(j >> 16));
  return 3;
}

/// Code words of particle i's list js[0 .. n).
inline std::size_t words(std::size_t i, const std::uint32_t* js, std::size_t n) {
  std::size_t w = 0;
  std::int64_t prev = static_cast<std::int64_t>(i);
  for (std::size_t k = 0; k < n; ++k) {
    w += words(prev, js[k]);
    prev = js[k];
  }
  return w;
}

/// Writes particle i's list js[0 .. n) at `out`; returns the words written.
inline std::size_t encode(std::size_t i, const std::uint32_t* js, std::size_t n,
                          std::int16_t* out) {
  std::size_t w = 0;
  std::int64_t prev = static_cast<std::int64_t>(i);
  for (std::size_t k = 0; k < n; ++k) {
    w += encode(prev, js[k], out + w);
    prev = js[k];
  }
  return w;
}

/// Calls f(j) for every index coded in code[begin, end) of particle i's list, in order.
template <class F>
inline void decode(std::size_t i, const std::int16_t* code, std::size_t begin, std::size_t end,
                   F&& f) {
  std::int64_t j = static_cast<std::int64_t>(i);
  for (std::size_t k = begin; k < end;) {
    const std::int16_t c = code[k++];
    if (c != kEscape) [[likely]] {
      j += c;
    } else {
      j = static_cast<std::int64_t>(static_cast<std::uint16_t>(code[k])) |
          (static_cast<std::int64_t>(static_cast<std::uint16_t>(code[k + 1])) << 16);
      k += 2;
    }
    f(static_cast<std::uint32_t>(j));
  }
}

}  // namespace list_code

/// Which wall particles get lists: none, or with their fluid partners only (a sum over a
/// wall's fluid neighbours, e.g. the Adami wall pressure), or with every partner.
enum class WallLists : std::uint8_t { None = 0, FluidPartners = 1, All = 2 };

template <int D>
class NeighbourList {
 public:
  /// Candidates: for every local particle (walls as `walls` says), all particles closer than
  /// `radius`, excluding itself. `grid` gives the cell alignment and edge (>= radius).
  /// Remembers the local positions for displacement(). Call select() before reading pairs.
  /// The candidates' code is allocated at the last build's size plus 1/32 (at the exact,
  /// counted size at the first build or when that is short), never grown by doubling; the
  /// build's scratch and the last step's pairs are released, so a build never holds two
  /// generations of lists.
  void build(const Particles<D>& particles, const CellGrid<D>& grid, double radius,
             WallLists walls);
  void build(const Particles<D>& particles, const CellGrid<D>& grid, double radius,
             bool wall_lists) {
    build(particles, grid, radius, wall_lists ? WallLists::All : WallLists::None);
  }

  /// The pairs of this step: the candidates closer than the kernel's support at the current
  /// positions, with W(r) cached when `cache_w` and dW/dr / r when `cache_g`. With `density`
  /// (at least one entry per local particle; the simulation passes the particles' rho, which
  /// select() does not read), also (*density)[i] = m_i W(0) + sum_j m_j W_ij over the pairs in
  /// list order, each W rounded to PairReal first: bitwise the sum a loop over the cached W
  /// would make.
  void select(const Particles<D>& particles, const SmoothingKernel<D>& kernel, bool cache_w,
              bool cache_g, std::vector<double>* density = nullptr);

  /// Largest distance a local particle has moved since the last build() (this rank only).
  /// Only fluid particles move (the integrator and every phase leave walls in place), so only
  /// their build positions are kept.
  double displacement(const Particles<D>& particles) const;
  /// The positions the last build() remembered of the local fluid particles, in local order
  /// (a wall's build position is its position). A checkpoint saves them: a restart rebuilds
  /// the lists from them, as the uninterrupted run built them.
  const std::vector<Vec<D>>& build_positions() const { return x_build_; }

  /// One-shot search (candidates = pairs): every local particle's neighbours within `radius`,
  /// no kernel values.
  void build(const Particles<D>& particles, const CellGrid<D>& grid, double radius);

  /// One-shot search within the kernel's support with W and dW/dr / r cached per pair, for
  /// every local particle (walls included).
  void build(const Particles<D>& particles, const CellGrid<D>& grid,
             const SmoothingKernel<D>& kernel);

  /// Pair k = offset(i) .. offset(i + 1) - 1 of particle i, with the kernel cache w(k) = W(r)
  /// and g(k) = dW/dr / r, so grad_i W = g(k) * (x_i - x_j). The neighbour of pair k is what
  /// for_each() gives with it: the indices are coded (list_code), not stored one per pair.
  std::size_t offset(std::size_t i) const { return offsets_[i]; }
  double w(std::size_t k) const { return static_cast<double>(w_[k]); }
  double g(std::size_t k) const { return static_cast<double>(g_[k]); }

  /// Calls f(j, k) for every pair k of particle i (neighbour j), in list order: the one pair
  /// loop of the code, so that sums keep the order the determinism rule needs.
  template <class F>
  void for_each(std::size_t i, F&& f) const {
    const std::size_t k0 = offsets_[i], n = offsets_[i + 1] - k0;
    const std::size_t c0 = code_offsets_[i], c1 = code_offsets_[i + 1];
    if (c1 - c0 == n) [[likely]] {  // one word per pair: no escape, a counted loop
      const std::int16_t* code = code_.data() + c0;
      std::int64_t j = static_cast<std::int64_t>(i);
      for (std::size_t q = 0; q < n; ++q) {
        j += code[q];
        f(static_cast<std::uint32_t>(j), k0 + q);
      }
      return;
    }
    std::size_t k = k0;
    list_code::decode(i, code_.data(), c0, c1, [&](std::uint32_t j) { f(j, k++); });
  }

  std::size_t size() const { return offsets_.empty() ? 0 : offsets_.size() - 1; }
  std::size_t count(std::size_t i) const { return offsets_[i + 1] - offsets_[i]; }
  std::size_t total_pairs() const { return offsets_.empty() ? 0 : offsets_.back(); }
  std::size_t total_candidates() const { return n_candidates_; }
  bool cached_w() const { return cached_w_; }
  bool cached_g() const { return cached_g_; }
  /// Whether the last select() summed the density (into the array it was given).
  bool summed_density() const { return summed_density_; }
  /// Frees this step's pairs (index, W, dW/dr / r; the offsets and counts stay) once no phase
  /// reads them any more: the next select() rebuilds them. The candidates stay.
  void release_pairs();
  /// Frees the candidates too (their code and offsets; build positions, offsets and counts
  /// stay): before a rebuild, whose migration and re-sort would outdate their indices anyway,
  /// so that the old lists do not sit next to the migration's and the sort's copies of the
  /// particle arrays (that was the peak of a DFSPH run, docs/benchmarks.md).
  void release_candidates();
  /// Bytes the lists hold now (capacities of every array, scratch included).
  std::size_t bytes() const;

 private:
  // Candidates (Verlet lists) and the local fluid positions at their build. Particle i's
  // candidates are coded (list_code) in cand_code_[cand_offsets_[i], cand_offsets_[i + 1]).
  // Offsets are 32-bit: build() and select() refuse more than 2^32 - 1 words on one rank.
  HugeVector<std::uint32_t> cand_offsets_;
  HugeVector<std::int16_t> cand_code_;
  std::size_t n_candidates_ = 0, most_ = 0;  ///< candidates in all, and of the fullest list
  std::size_t last_words_ = 0;               ///< code words of the last build (sizes the next one)
  std::vector<Vec<D>> x_build_;
  double radius_ = 0.0;
  // The pairs of this step (the arrays hold a little more than offsets_.back(): grown to an
  // estimate of the step's count, never by doubling).
  // Pair k of particle i is pair number offsets_[i] + n (its W and dW/dr / r: w_[k], g_[k]);
  // the neighbours' indices are coded as the candidates' are (list_code), particle i's in
  // code_[code_offsets_[i], code_offsets_[i + 1]): ~2 B per pair instead of 4 (a 4-byte index
  // per pair was 29 % of the peak memory of a DFSPH run at 537,728 particles).
  HugeVector<std::uint32_t> offsets_, code_offsets_;
  HugeVector<std::int16_t> code_;
  HugeVector<PairReal> w_, g_;
  std::vector<std::uint32_t> found_;                ///< one particle's candidates during select()
  std::vector<double> r2_, w_scratch_, g_scratch_;  ///< one particle's r^2, W, dW/dr / r
  std::size_t last_pairs_ = 0;                      ///< the pair count of the last select()
  std::size_t last_code_ = 0;                       ///< the pairs' code words of the last select()
  bool cached_w_ = false, cached_g_ = false, summed_density_ = false;
};

}  // namespace hybridsph
