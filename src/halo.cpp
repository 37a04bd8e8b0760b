#include "hybridsph/halo.hpp"

#include <algorithm>
#include <stdexcept>

namespace hybridsph {

namespace {
double now() {
  return MPI_Wtime();
}
}  // namespace

template <int D>
Halo<D>::Halo(MPI_Comm comm, const CellGrid<D>& grid, const Decomposition& decomposition)
    : comm_(comm), grid_(grid), decomposition_(&decomposition) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &nranks_);
  compute_cell_targets();
}

// For every cell this rank owns: the (rank, image) pairs that need copies of its particles.
// A neighbour cell across a periodic face is reached through an image shifted by one period
// (shift +L when the neighbour sits at the high end, i.e. the stencil wrapped below 0).
template <int D>
void Halo<D>::compute_cell_targets() {
  // shifts_[s] for s = sum_k (o_k + 1) 3^k with o_k in {-1, 0, 1}: the image offset o * L.
  int nshift = 1;
  for (int k = 0; k < D; ++k) nshift *= 3;
  shifts_.assign(static_cast<std::size_t>(nshift), Vec<D>::Zero());
  for (int s = 0; s < nshift; ++s) {
    int rest = s;
    for (int k = 0; k < D; ++k) {
      shifts_[s][k] = (rest % 3 - 1) * grid_.length(k);
      rest /= 3;
    }
  }
  const int none = (nshift - 1) / 2;  // all o_k = 0

  targets_.assign(static_cast<std::size_t>(grid_.size()), {});
  for (std::int64_t cell = 0; cell < grid_.size(); ++cell) {
    if (decomposition_->owner(cell) != rank_) continue;
    const auto c = grid_.coords(cell);
    auto& out = targets_[static_cast<std::size_t>(cell)];
    for (int s = 0; s < nshift; ++s) {  // the stencil offset, encoded like the shifts
      if (s == none) continue;
      std::array<int, D> n;
      int shift = 0, weight = 1;
      bool inside = true;
      int rest = s;
      for (int k = 0; k < D; ++k) {
        const int o = rest % 3 - 1;
        rest /= 3;
        n[k] = c[k] + o;
        int image = 0;
        if (n[k] < 0 || n[k] >= grid_.n(k)) {
          if (!grid_.periodic(k)) {
            inside = false;
            break;
          }
          image = n[k] < 0 ? 1 : -1;
          n[k] = (n[k] + grid_.n(k)) % grid_.n(k);
        }
        shift += (image + 1) * weight;
        weight *= 3;
      }
      if (!inside) continue;
      const int owner = decomposition_->owner(grid_.linear(n));
      if (owner == rank_ && shift == none) continue;  // a plain neighbour of my own
      const Target t{owner, shift};
      if (std::none_of(out.begin(), out.end(),
                       [&](const Target& u) { return u.rank == t.rank && u.shift == t.shift; }))
        out.push_back(t);
      if (owner != rank_) neighbour_ranks_.push_back(owner);
    }
  }
  std::sort(neighbour_ranks_.begin(), neighbour_ranks_.end());
  neighbour_ranks_.erase(std::unique(neighbour_ranks_.begin(), neighbour_ranks_.end()),
                         neighbour_ranks_.end());
}

template <int D>
std::vector<double> Halo<D>::exchange_neighbours(const std::vector<std::vector<double>>& send,
                                                 std::vector<int>& counts, bool counts_known) {
  constexpr int kCountTag = 7001, kDataTag = 7002;
  const std::size_t nn = neighbour_ranks_.size();
  std::vector<MPI_Request> requests;
  requests.reserve(2 * nn);
  if (!counts_known) counts.assign(static_cast<std::size_t>(nranks_), 0);
  counts[rank_] = static_cast<int>(send[rank_].size());
  if (!counts_known) {
    std::vector<int> send_counts(nn);
    for (std::size_t k = 0; k < nn; ++k) {
      const int r = neighbour_ranks_[k];
      send_counts[k] = static_cast<int>(send[r].size());
      requests.emplace_back();
      MPI_Irecv(&counts[r], 1, MPI_INT, r, kCountTag, comm_, &requests.back());
      requests.emplace_back();
      MPI_Isend(&send_counts[k], 1, MPI_INT, r, kCountTag, comm_, &requests.back());
    }
    MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
    requests.clear();
  }
  std::vector<std::size_t> displ(static_cast<std::size_t>(nranks_) + 1, 0);
  for (int r = 0; r < nranks_; ++r) displ[r + 1] = displ[r] + static_cast<std::size_t>(counts[r]);
  std::vector<double> recv(displ.back());
  std::copy(send[rank_].begin(), send[rank_].end(),
            recv.begin() + static_cast<std::ptrdiff_t>(displ[rank_]));
  for (const int r : neighbour_ranks_) {
    if (counts[r] > 0) {
      requests.emplace_back();
      MPI_Irecv(recv.data() + displ[r], counts[r], MPI_DOUBLE, r, kDataTag, comm_,
                &requests.back());
    }
    if (!send[r].empty()) {
      requests.emplace_back();
      MPI_Isend(send[r].data(), static_cast<int>(send[r].size()), MPI_DOUBLE, r, kDataTag, comm_,
                &requests.back());
      stats_.bytes_sent += static_cast<std::int64_t>(send[r].size() * sizeof(double));
      ++stats_.messages;
    }
  }
  MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
  return recv;
}

template <int D>
std::vector<double> Halo<D>::exchange(const std::vector<std::vector<double>>& send,
                                      std::vector<int>& recv_counts) {
  std::vector<int> send_counts(static_cast<std::size_t>(nranks_));
  for (int r = 0; r < nranks_; ++r) send_counts[r] = static_cast<int>(send[r].size());
  recv_counts.assign(static_cast<std::size_t>(nranks_), 0);
  MPI_Alltoall(send_counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, comm_);
  std::vector<int> sdispl(static_cast<std::size_t>(nranks_), 0),
      rdispl(static_cast<std::size_t>(nranks_), 0);
  std::vector<double> flat;
  for (int r = 0; r < nranks_; ++r) {
    sdispl[r] = static_cast<int>(flat.size());
    flat.insert(flat.end(), send[r].begin(), send[r].end());
    if (r > 0) rdispl[r] = rdispl[r - 1] + recv_counts[r - 1];
    if (r != rank_ && !send[r].empty()) {
      stats_.bytes_sent += static_cast<std::int64_t>(send[r].size() * sizeof(double));
      ++stats_.messages;
    }
  }
  std::vector<double> recv(static_cast<std::size_t>(rdispl.back() + recv_counts.back()));
  MPI_Alltoallv(flat.data(), send_counts.data(), sdispl.data(), MPI_DOUBLE, recv.data(),
                recv_counts.data(), rdispl.data(), MPI_DOUBLE, comm_);
  return recv;
}

template <int D>
std::int64_t Halo<D>::migrate(Particles<D>& particles) {
  const double t0 = now();
  particles.drop_ghosts();
  const FieldSet fields = particles.enabled();
  std::vector<std::vector<double>> send(static_cast<std::size_t>(nranks_));
  std::int64_t sent = 0;
  const Vec<D> no_shift = Vec<D>::Zero();
  for (std::size_t i = 0; i < particles.n_local;) {
    grid_.wrap(particles.x[i]);
    const int owner = decomposition_->owner(grid_.owning_cell(particles.x[i]));
    if (owner == rank_) {
      ++i;
      continue;
    }
    particles.pack(i, fields, no_shift, send[owner]);
    particles.erase_local_swap(i);  // i now holds the former last particle: look at it next
    ++sent;
  }
  std::vector<int> counts;
  const std::vector<double> recv = exchange(send, counts);
  const std::size_t record = Particles<D>::record_size(fields);
  const std::size_t incoming = recv.size() / record;
  std::size_t i = particles.n_local;
  particles.n_local += incoming;
  particles.resize(particles.n_local);
  for (const double* in = recv.data(); in < recv.data() + recv.size(); ++i)
    in = particles.unpack(i, fields, in);
  stats_.seconds += now() - t0;
  return sent;
}

template <int D>
void Halo<D>::build(Particles<D>& particles, FieldSet fields) {
  const double t0 = now();
  fields |= FieldSet{Field::Position, Field::Velocity};
  particles.drop_ghosts();
  send_index_.clear();
  send_shift_.clear();
  send_rank_.clear();
  std::vector<std::vector<double>> send(static_cast<std::size_t>(nranks_));
  // Grouped by destination so that refresh() can replay the same order.
  std::vector<std::vector<std::pair<std::size_t, int>>> lists(static_cast<std::size_t>(nranks_));
  for (std::size_t i = 0; i < particles.n_local; ++i) {
    const auto& targets = targets_[static_cast<std::size_t>(grid_.owning_cell(particles.x[i]))];
    for (const Target& t : targets) lists[t.rank].emplace_back(i, t.shift);
  }
  send_begin_.assign(static_cast<std::size_t>(nranks_) + 1, 0);
  for (int r = 0; r < nranks_; ++r) {
    for (const auto& [i, s] : lists[r]) {
      particles.pack(i, fields, shifts_[s], send[r]);
      send_index_.push_back(i);
      send_shift_.push_back(s);
      send_rank_.push_back(r);
    }
    send_begin_[r + 1] = send_index_.size();
  }
  for (int r = 0; r < nranks_; ++r)
    if (r != rank_ && !send[r].empty() &&
        !std::binary_search(neighbour_ranks_.begin(), neighbour_ranks_.end(), r))
      throw std::logic_error("halo: a ghost for a rank that shares no cell");
  std::vector<int> counts;
  const std::vector<double> recv = exchange_neighbours(send, counts, false);
  const std::size_t record = Particles<D>::record_size(fields);
  recv_records_.assign(static_cast<std::size_t>(nranks_), 0);  // for refresh()
  for (int r = 0; r < nranks_; ++r) recv_records_[r] = counts[r] / static_cast<int>(record);
  std::size_t i = particles.n_local;
  particles.resize(particles.n_local + recv.size() / record);
  for (const double* in = recv.data(); in < recv.data() + recv.size(); ++i)
    in = particles.unpack(i, fields, in);
  // The fluid records, for the fields refresh() sends to fluid ghosts only (kWallConstant).
  send_fluid_.clear();
  send_fluid_begin_.assign(static_cast<std::size_t>(nranks_) + 1, 0);
  for (int r = 0; r < nranks_; ++r) {
    for (std::size_t k = send_begin_[r]; k < send_begin_[r + 1]; ++k)
      if (particles.kind[send_index_[k]] == Kind::Fluid) send_fluid_.push_back(k);
    send_fluid_begin_[r + 1] = send_fluid_.size();
  }
  recv_fluid_.clear();
  recv_fluid_begin_.assign(static_cast<std::size_t>(nranks_) + 1, 0);
  std::size_t first = particles.n_local;  // the first ghost from rank r
  for (int r = 0; r < nranks_; ++r) {
    const std::size_t end = first + static_cast<std::size_t>(recv_records_[r]);
    for (std::size_t g = first; g < end; ++g)
      if (particles.kind[g] == Kind::Fluid) recv_fluid_.push_back(g);
    recv_fluid_begin_[r + 1] = recv_fluid_.size();
    first = end;
  }
  stats_.seconds += now() - t0;
}

// The message to rank r holds, field after field (FieldSet order), that field's values of the
// records of the last build to r, in the build's order (a kWallConstant field: of its fluid
// records only); the ghosts from rank r sit in the build's order too, after those of the ranks
// before r, and both sides know which records are fluid from the build. A ghost's mass, id and
// kind do not change between builds, so they do not travel (they were 3 of the 5 doubles of a
// density and pressure refresh, 3 of the 4 of a DFSPH pressure refresh: docs/scaling.md), nor
// do a wall ghost's position and velocity.
template <int D>
void Halo<D>::refresh(Particles<D>& particles, FieldSet fields) {
  if (fields.empty()) return;
  const double t0 = now();
  const FieldSet fluid_only = fields & kWallConstant, all = fields.without(kWallConstant);
  std::size_t width_all = 0, width_fluid = 0;  // doubles per record, per fluid record
  all.for_each([&](Field f) { width_all += is_vector_field(f) ? D : 1; });
  fluid_only.for_each([&](Field f) { width_fluid += is_vector_field(f) ? D : 1; });
  std::vector<std::vector<double>> send(static_cast<std::size_t>(nranks_));
  for (int r = 0; r < nranks_; ++r) {
    const std::size_t begin = send_begin_[r], end = send_begin_[r + 1];
    const std::size_t fbegin = send_fluid_begin_[r], fend = send_fluid_begin_[r + 1];
    const std::size_t size = (end - begin) * width_all + (fend - fbegin) * width_fluid;
    if (size == 0) continue;
    std::vector<double>& out = send[r];
    out.resize(size);
    double* o = out.data();
    // The records a field travels for: every record of the build to r, or its fluid ones.
    auto records = [&](Field f, auto&& fn) {
      if (fluid_only.has(f))
        for (std::size_t q = fbegin; q < fend; ++q) fn(send_fluid_[q]);
      else
        for (std::size_t k = begin; k < end; ++k) fn(k);
    };
    fields.for_each([&](Field f) {
      if (f == Field::Position) {
        records(f, [&](std::size_t k) {
          const Vec<D> value = particles.x[send_index_[k]] + shifts_[send_shift_[k]];
          for (int c = 0; c < D; ++c) *o++ = value[c];
        });
      } else if (is_vector_field(f)) {
        const std::vector<Vec<D>>& values = particles.vec(f);
        records(f, [&](std::size_t k) {
          for (int c = 0; c < D; ++c) *o++ = values[send_index_[k]][c];
        });
      } else {
        const std::vector<double>& values = particles.scalar(f);
        records(f, [&](std::size_t k) { *o++ = values[send_index_[k]]; });
      }
    });
  }
  std::vector<int> counts(static_cast<std::size_t>(nranks_), 0);
  for (int r = 0; r < nranks_; ++r)
    counts[r] = static_cast<int>(static_cast<std::size_t>(recv_records_[r]) * width_all +
                                 (recv_fluid_begin_[r + 1] - recv_fluid_begin_[r]) * width_fluid);
  const std::vector<double> recv = exchange_neighbours(send, counts, true);
  const double* in = recv.data();
  std::size_t first = particles.n_local;  // the first ghost from rank r
  for (int r = 0; r < nranks_; ++r) {
    const auto n = static_cast<std::size_t>(recv_records_[r]);
    // The ghosts a field arrives for: every ghost from r, or its fluid ones.
    auto ghosts = [&](Field f, auto&& fn) {
      if (fluid_only.has(f))
        for (std::size_t q = recv_fluid_begin_[r]; q < recv_fluid_begin_[r + 1]; ++q)
          fn(recv_fluid_[q]);
      else
        for (std::size_t g = first; g < first + n; ++g) fn(g);
    };
    fields.for_each([&](Field f) {
      if (is_vector_field(f)) {
        std::vector<Vec<D>>& values = particles.vec(f);
        ghosts(f, [&](std::size_t g) {
          for (int c = 0; c < D; ++c) values[g][c] = *in++;
        });
      } else {
        std::vector<double>& values = particles.scalar(f);
        ghosts(f, [&](std::size_t g) { values[g] = *in++; });
      }
    });
    first += n;
  }
  stats_.seconds += now() - t0;
}

template class Halo<1>;
template class Halo<2>;
template class Halo<3>;

}  // namespace hybridsph
