#include "hybridsph/list_reuse.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hybridsph {

namespace {

constexpr int kTag = 7307;  ///< the boxes' exchange (complete before holds() returns)
/// Displacements are counted in units of skin / kUnits; a box reaches at most kReach units
/// from 0 (8 skins: farther, the answer is "rebuild").
constexpr double kUnits = 4096.0, kReach = 32000.0;
constexpr std::int16_t kEmptyLo = std::numeric_limits<std::int16_t>::max();
constexpr std::int16_t kEmptyHi = std::numeric_limits<std::int16_t>::min();

}  // namespace

template <int D>
bool RelativeListReuse<D>::Cells::empty() const {
  for (int k = 0; k < D; ++k)
    if (lo[k] > hi[k]) return true;
  return false;
}

template <int D>
std::int64_t RelativeListReuse<D>::Cells::size() const {
  if (empty()) return 0;
  std::int64_t n = 1;
  for (int k = 0; k < D; ++k) n *= hi[k] - lo[k] + 1;
  return n;
}

template <int D>
typename RelativeListReuse<D>::Cells RelativeListReuse<D>::Cells::grown(int by) const {
  Cells g = *this;
  for (int k = 0; k < D; ++k) {
    g.lo[k] -= by;
    g.hi[k] += by;
  }
  return g;
}

template <int D>
typename RelativeListReuse<D>::Cells RelativeListReuse<D>::Cells::meet(const Cells& o) const {
  Cells m;
  for (int k = 0; k < D; ++k) {
    m.lo[k] = std::max(lo[k], o.lo[k]);
    m.hi[k] = std::min(hi[k], o.hi[k]);
  }
  return m;
}

template <int D>
std::array<std::int64_t, D> RelativeListReuse<D>::Cells::strides() const {
  std::array<std::int64_t, D> stride;
  std::int64_t s = 1;
  for (int k = 0; k < D; ++k) {
    stride[k] = s;
    s *= hi[k] - lo[k] + 1;
  }
  return stride;
}

template <int D>
std::int64_t RelativeListReuse<D>::Cells::index(const std::array<int, D>& c,
                                                const std::array<std::int64_t, D>& stride) const {
  std::int64_t at = 0;
  for (int k = 0; k < D; ++k) at += (c[k] - lo[k]) * stride[k];
  return at;
}

template <int D>
template <class F>
void RelativeListReuse<D>::for_each_cell(const Cells& part, const Cells& region, F&& f) {
  if (part.empty()) return;
  const auto stride = region.strides();
  std::array<int, D> c = part.lo;
  while (true) {
    c[0] = part.lo[0];
    for (std::int64_t at = region.index(c, stride); c[0] <= part.hi[0]; ++c[0], ++at) f(c, at);
    int k = 1;
    for (; k < D; ++k) {
      if (++c[k] <= part.hi[k]) break;
      c[k] = part.lo[k];
    }
    if (k == D) return;
  }
}

template <int D>
void RelativeListReuse<D>::release() {
  std::vector<std::int16_t>().swap(boxes_);
  std::vector<std::int16_t>().swap(send_);
  std::vector<std::int16_t>().swap(receive_);
}

template <int D>
bool RelativeListReuse<D>::cell_of(const Vec<D>& x, std::array<int, D>& c) const {
  // The floor of the scaled offset in double: a non-finite or far position fails the range
  // test before any conversion to int.
  for (int k = 0; k < D; ++k) {
    const double f = std::floor((x[k] - grid_.lo()[k]) / grid_.edge(k));
    if (!(f >= -margin_[k] && f <= grid_.n(k) - 1.0 + margin_[k])) return false;
    c[k] = static_cast<int>(f);
  }
  return true;
}

template <int D>
std::int64_t RelativeListReuse<D>::wall_bit(const std::array<int, D>& c) const {
  std::int64_t at = 0, stride = 1;
  for (int k = 0; k < D; ++k) {
    const int width = grid_.n(k) + 2 * margin_[k];
    const int ck = c[k] + margin_[k];
    if (ck < 0 || ck >= width) return -1;
    at += ck * stride;
    stride *= width;
  }
  return at;
}

template <int D>
void RelativeListReuse<D>::map_walls(MPI_Comm comm, const Particles<D>& p) {
  std::int64_t bits = 1;
  for (int k = 0; k < D; ++k) bits *= grid_.n(k) + 2 * margin_[k];
  walls_.assign(static_cast<std::size_t>((bits + 63) / 64), 0);
  int outside = 0;
  std::array<int, D> c{};
  for (std::size_t i = 0; i < p.n_local; ++i) {
    if (p.kind[i] == Kind::Fluid) continue;
    if (!cell_of(p.x[i], c)) {
      outside = 1;
      continue;
    }
    const auto at = static_cast<std::uint64_t>(wall_bit(c));
    walls_[at / 64] |= std::uint64_t{1} << (at % 64);
  }
  MPI_Allreduce(MPI_IN_PLACE, walls_.data(), static_cast<int>(walls_.size()), MPI_UINT64_T, MPI_BOR,
                comm);
  MPI_Allreduce(MPI_IN_PLACE, &outside, 1, MPI_INT, MPI_MAX, comm);
  walls_outside_ = outside != 0;
  walls_mapped_ = true;
}

template <int D>
bool RelativeListReuse<D>::holds(MPI_Comm comm, const Particles<D>& p,
                                 const std::vector<Vec<D>>& x_build, double skin) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  if (!walls_mapped_) map_walls(comm, p);  // collective: the first test is on every rank
  const std::size_t n = p.n_local;
  bool ok = !walls_outside_;
  for (int k = 0; k < D; ++k) ok = ok && !grid_.periodic(k);
  Cells own;  // the cells of this rank's fluid
  own.lo.fill(std::numeric_limits<int>::max());
  own.hi.fill(std::numeric_limits<int>::min());
  // Each displacement component in units, widened by one unit each way, so that the rounding
  // of the scaling cannot narrow a box.
  const double per_unit = kUnits / skin;
  const auto units = [&](double d, int& lo, int& hi) {
    const double u = d * per_unit;
    if (!(std::abs(u) <= kReach)) return false;
    lo = static_cast<int>(std::floor(u)) - 1;
    hi = static_cast<int>(std::ceil(u)) + 1;
    return true;
  };
  std::array<int, D> c{};
  int ulo = 0, uhi = 0;
  for (std::size_t i = 0, f = 0; ok && i < n; ++i) {
    if (p.kind[i] != Kind::Fluid) continue;
    if (!cell_of(p.x[i], c)) {
      ok = false;
      break;
    }
    for (int k = 0; k < D; ++k) ok = ok && units(p.x[i][k] - x_build[f][k], ulo, uhi);
    ++f;
    for (int k = 0; k < D; ++k) {
      own.lo[k] = std::min(own.lo[k], c[k]);
      own.hi[k] = std::max(own.hi[k], c[k]);
    }
  }
  // Every rank's fluid cell box and verdict so far: one small gather, and a failure anywhere
  // answers "rebuild" on every rank without further communication.
  std::array<int, 2 * D + 1> me;
  for (int k = 0; k < D; ++k) {
    me[k] = own.lo[k];
    me[D + k] = own.hi[k];
  }
  me[2 * D] = ok ? 1 : 0;
  std::vector<int> all(static_cast<std::size_t>(size) * (2 * D + 1));
  MPI_Allgather(me.data(), 2 * D + 1, MPI_INT, all.data(), 2 * D + 1, MPI_INT, comm);
  std::vector<Cells> boxes(static_cast<std::size_t>(size));
  for (int q = 0; q < size; ++q) {
    const int* b = &all[static_cast<std::size_t>(q) * (2 * D + 1)];
    if (b[2 * D] == 0) {
      release();
      return false;
    }
    for (int k = 0; k < D; ++k) {
      boxes[q].lo[k] = b[k];
      boxes[q].hi[k] = b[D + k];
    }
  }

  // This rank's fluid displacement boxes, over its fluid's cells and the layer around them.
  const Cells box = own.grown(1);
  const std::size_t cells = static_cast<std::size_t>(box.size());
  boxes_.assign(2 * D * cells, kEmptyLo);
  for (std::size_t k = 0; k < cells; ++k)
    std::fill_n(boxes_.begin() + static_cast<std::ptrdiff_t>((2 * k + 1) * D), D, kEmptyHi);
  const auto stride = box.strides();
  for (std::size_t i = 0, f = 0; i < n; ++i) {
    if (p.kind[i] != Kind::Fluid) continue;
    cell_of(p.x[i], c);
    std::int16_t* b = &boxes_[2 * D * static_cast<std::size_t>(box.index(c, stride))];
    for (int k = 0; k < D; ++k) {
      units(p.x[i][k] - x_build[f][k], ulo, uhi);
      b[k] = static_cast<std::int16_t>(std::min<int>(b[k], ulo));
      b[D + k] = static_cast<std::int16_t>(std::max<int>(b[D + k], uhi));
    }
    ++f;
  }

  // Exchange with every rank whose fluid cells lie within one cell of this rank's: each sends
  // the other the boxes of its own cells in the other's grown box (the relation is symmetric).
  std::vector<int> partners;
  std::vector<std::size_t> send_at{0}, receive_at{0};
  for (int q = 0; q < size; ++q) {
    if (q == rank || own.empty() || boxes[q].empty()) continue;
    const Cells out = own.meet(boxes[q].grown(1)), in = boxes[q].meet(box);
    if (out.empty()) continue;
    partners.push_back(q);
    send_at.push_back(send_at.back() + 2 * D * static_cast<std::size_t>(out.size()));
    receive_at.push_back(receive_at.back() + 2 * D * static_cast<std::size_t>(in.size()));
  }
  send_.resize(send_at.back());
  receive_.resize(receive_at.back());
  std::vector<MPI_Request> requests;
  requests.reserve(2 * partners.size());
  for (std::size_t m = 0; m < partners.size(); ++m) {
    const int q = partners[m];
    std::int16_t* out = send_.data() + send_at[m];
    for_each_cell(own.meet(boxes[q].grown(1)), box,
                  [&](const std::array<int, D>&, std::int64_t at) {
                    out = std::copy_n(&boxes_[2 * D * static_cast<std::size_t>(at)], 2 * D, out);
                  });
    requests.emplace_back();
    MPI_Irecv(receive_.data() + receive_at[m], static_cast<int>(receive_at[m + 1] - receive_at[m]),
              MPI_INT16_T, q, kTag, comm, &requests.back());
    requests.emplace_back();
    MPI_Isend(send_.data() + send_at[m], static_cast<int>(send_at[m + 1] - send_at[m]), MPI_INT16_T,
              q, kTag, comm, &requests.back());
  }
  MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
  for (std::size_t m = 0; m < partners.size(); ++m) {
    const std::int16_t* in = receive_.data() + receive_at[m];
    for_each_cell(boxes[partners[m]].meet(box), box,
                  [&](const std::array<int, D>&, std::int64_t at) {
                    std::int16_t* b = &boxes_[2 * D * static_cast<std::size_t>(at)];
                    for (int k = 0; k < D; ++k) {
                      b[k] = std::min(b[k], in[k]);
                      b[D + k] = std::max(b[D + k], in[D + k]);
                    }
                    in += 2 * D;
                  });
  }

  // The test: every cell of this rank's fluid box that holds fluid (of any rank) against
  // itself and the 3^D - 1 cells around it, each cell's box with 0 added where it holds a wall
  // (walls do not move). So every pair of cells with fluid in one of them is
  // tested (a pair of fluid cells twice, with the same boxes); walls among themselves need no
  // test. In units, exactly.
  constexpr int kStencil = D == 1 ? 3 : D == 2 ? 9 : 27;
  std::array<std::array<int, D>, kStencil> around;
  for (int s = 0; s < kStencil; ++s) {
    int rest = s;
    for (int k = 0; k < D; ++k) {
      around[s][k] = rest % 3 - 1;
      rest /= 3;
    }
  }
  const auto effective = [&](const std::array<int, D>& cell, std::size_t at,
                             std::array<int, 2 * D>& e) {
    const std::int16_t* b = &boxes_[2 * D * at];
    for (int k = 0; k < 2 * D; ++k) e[k] = b[k];
    const std::int64_t bit = wall_bit(cell);
    if (bit >= 0 && (walls_[static_cast<std::size_t>(bit) / 64] >> (bit % 64) & 1u))
      for (int k = 0; k < D; ++k) {  // exactly 0: no rounding to widen for
        e[k] = std::min(e[k], 0);
        e[D + k] = std::max(e[D + k], 0);
      }
    return e[0] <= e[D];  // nonempty
  };
  constexpr std::int64_t kLimit = static_cast<std::int64_t>(kUnits * kUnits);  // skin^2
  for_each_cell(own, box, [&](const std::array<int, D>& cell, std::int64_t at) {
    if (!ok) return;
    const std::int16_t* fluid = &boxes_[2 * D * static_cast<std::size_t>(at)];
    if (fluid[0] > fluid[D]) return;  // no fluid here
    std::array<int, 2 * D> a, b;
    effective(cell, static_cast<std::size_t>(at), a);
    for (const auto& o : around) {
      std::array<int, D> other;
      std::int64_t off = 0;
      for (int k = 0; k < D; ++k) {
        other[k] = cell[k] + o[k];
        off += o[k] * stride[k];
      }
      if (!effective(other, static_cast<std::size_t>(at + off), b)) continue;
      std::int64_t d2 = 0;
      for (int k = 0; k < D; ++k) {
        const std::int64_t e = std::max(a[D + k] - b[k], b[D + k] - a[k]);
        d2 += e * e;
      }
      if (d2 > kLimit) {
        ok = false;
        return;
      }
    }
  });
  int verdict = ok ? 1 : 0;
  MPI_Allreduce(MPI_IN_PLACE, &verdict, 1, MPI_INT, MPI_MIN, comm);
  release();
  return verdict == 1;
}

template class RelativeListReuse<1>;
template class RelativeListReuse<2>;
template class RelativeListReuse<3>;

}  // namespace hybridsph
