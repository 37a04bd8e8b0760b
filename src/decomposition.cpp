#include "hybridsph/decomposition.hpp"

#include <metis.h>

#include <algorithm>
#include <array>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace hybridsph {

template <int D>
Decomposition slab_decomposition(MPI_Comm comm, const CellGrid<D>& grid,
                                 const std::vector<Vec<D>>& local_positions,
                                 const std::vector<int>& local_work, int axis) {
  int nranks = 1;
  MPI_Comm_size(comm, &nranks);
  const int layers = grid.n(axis);
  if (layers < nranks) {
    std::ostringstream msg;
    msg << "the domain has " << layers << " cell layers along axis "
        << "xyz"[axis] << ", fewer than the " << nranks << " ranks asked for; use at most "
        << layers << " ranks or a larger domain";
    throw std::invalid_argument(msg.str());
  }
  std::vector<long long> count(static_cast<std::size_t>(layers), 0);
  for (std::size_t i = 0; i < local_positions.size(); ++i) {
    const auto c = grid.coords(grid.owning_cell(local_positions[i]));
    count[static_cast<std::size_t>(c[axis])] += local_work.empty() ? 1 : local_work[i];
  }
  MPI_Allreduce(MPI_IN_PLACE, count.data(), layers, MPI_LONG_LONG, MPI_SUM, comm);
  const long long total = std::accumulate(count.begin(), count.end(), 0LL);

  // Rank r starts at the first layer whose cumulative work reaches r/P of the total; every
  // rank keeps at least one layer.
  std::vector<int> first(static_cast<std::size_t>(nranks) + 1, 0);
  first[static_cast<std::size_t>(nranks)] = layers;
  long long cumulative = 0;
  int l = 0;
  for (int r = 1; r < nranks; ++r) {
    const double target = static_cast<double>(total) * r / nranks;
    while (l < layers && static_cast<double>(cumulative + count[l]) <= target)
      cumulative += count[l++];
    first[r] = std::clamp(l, first[r - 1] + 1, layers - (nranks - r));
  }
  std::vector<int> layer_rank(static_cast<std::size_t>(layers), 0);
  for (int r = 0; r < nranks; ++r)
    for (int k = first[r]; k < first[r + 1]; ++k) layer_rank[static_cast<std::size_t>(k)] = r;
  std::vector<int> owner(static_cast<std::size_t>(grid.size()));
  for (std::int64_t cell = 0; cell < grid.size(); ++cell)
    owner[static_cast<std::size_t>(cell)] = layer_rank[grid.coords(cell)[axis]];

  std::ostringstream what;
  what << nranks << " slab" << (nranks > 1 ? "s" : "") << " along "
       << "xyz"[axis] << " (" << layers << " cell layers)";
  return Decomposition(std::move(owner), nranks, what.str());
}

namespace {

/// Cells around `cell` (3^D - 1 offsets, wrapped across periodic faces, clipped elsewhere),
/// without `cell` itself and without repeats (an axis of one or two cells wraps onto itself).
template <int D>
void cell_neighbours(const CellGrid<D>& grid, std::int64_t cell, std::vector<idx_t>& out) {
  out.clear();
  const auto c = grid.coords(cell);
  int offsets = 1;
  for (int k = 0; k < D; ++k) offsets *= 3;
  for (int o = 0; o < offsets; ++o) {
    std::array<int, D> n = c;
    bool inside = true;
    int rest = o;
    for (int k = 0; k < D; ++k, rest /= 3) {
      n[k] += rest % 3 - 1;
      if (n[k] < 0 || n[k] >= grid.n(k)) {
        if (!grid.periodic(k)) inside = false;
        n[k] = (n[k] + grid.n(k)) % grid.n(k);
      }
    }
    if (!inside) continue;
    const std::int64_t m = grid.linear(n);
    if (m != cell) out.push_back(static_cast<idx_t>(m));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

}  // namespace

template <int D>
Decomposition metis_decomposition(MPI_Comm comm, const CellGrid<D>& grid,
                                  const std::vector<Vec<D>>& local_positions,
                                  const std::vector<int>& local_work) {
  int nranks = 1, rank = 0;
  MPI_Comm_size(comm, &nranks);
  MPI_Comm_rank(comm, &rank);
  const std::int64_t ncells = grid.size();
  if (ncells < nranks) {
    std::ostringstream msg;
    msg << "the domain has " << ncells << " cells, fewer than the " << nranks
        << " ranks asked for; use at most " << ncells << " ranks or a larger domain";
    throw std::invalid_argument(msg.str());
  }
  if (ncells > std::numeric_limits<idx_t>::max())
    throw std::invalid_argument("the cell grid is too large for METIS (32-bit indices)");
  std::vector<long long> count(static_cast<std::size_t>(ncells), 0);
  std::vector<long long> particles(static_cast<std::size_t>(ncells), 0);
  for (std::size_t i = 0; i < local_positions.size(); ++i) {
    const auto cell = static_cast<std::size_t>(grid.owning_cell(local_positions[i]));
    count[cell] += local_work.empty() ? 1 : local_work[i];
    ++particles[cell];
  }
  MPI_Allreduce(MPI_IN_PLACE, count.data(), static_cast<int>(ncells), MPI_LONG_LONG, MPI_SUM, comm);
  MPI_Allreduce(MPI_IN_PLACE, particles.data(), static_cast<int>(ncells), MPI_LONG_LONG, MPI_SUM,
                comm);
  const long long total = std::accumulate(count.begin(), count.end(), 0LL);
  // Vertex weights: 16 per unit of work plus 1, so empty cells weigh almost nothing but METIS
  // still spreads them (no zero-weight vertices); edge weights: particles at both ends plus 1.
  constexpr long long kPerParticle = 16;
  if ((total + 1) * kPerParticle + ncells > std::numeric_limits<idx_t>::max())
    throw std::invalid_argument("too much work for METIS's 32-bit weights");

  std::vector<int> owner(static_cast<std::size_t>(ncells), 0);
  long long edge_cut = 0;
  int status = METIS_OK;
  if (rank == 0 && nranks > 1) {
    std::vector<idx_t> xadj(static_cast<std::size_t>(ncells) + 1, 0), adjncy, adjwgt, vwgt;
    vwgt.reserve(static_cast<std::size_t>(ncells));
    std::vector<idx_t> around;
    for (std::int64_t cell = 0; cell < ncells; ++cell) {
      const auto nc = count[static_cast<std::size_t>(cell)];
      vwgt.push_back(static_cast<idx_t>(kPerParticle * nc + 1));
      cell_neighbours(grid, cell, around);
      for (idx_t m : around) {
        adjncy.push_back(m);
        adjwgt.push_back(static_cast<idx_t>(particles[static_cast<std::size_t>(cell)] +
                                            particles[static_cast<std::size_t>(m)] + 1));
      }
      xadj[static_cast<std::size_t>(cell) + 1] = static_cast<idx_t>(adjncy.size());
    }
    idx_t nvtxs = static_cast<idx_t>(ncells), ncon = 1, nparts = nranks, objval = 0;
    std::vector<idx_t> part(static_cast<std::size_t>(ncells), 0);
    idx_t options[METIS_NOPTIONS];
    METIS_SetDefaultOptions(options);
    options[METIS_OPTION_SEED] = 20261215;  // fixed: the same graph gives the same partition
    options[METIS_OPTION_NUMBERING] = 0;
    status = METIS_PartGraphKway(&nvtxs, &ncon, xadj.data(), adjncy.data(), vwgt.data(), nullptr,
                                 adjwgt.data(), &nparts, nullptr, nullptr, options, &objval,
                                 part.data());
    for (std::int64_t cell = 0; cell < ncells; ++cell)
      owner[static_cast<std::size_t>(cell)] =
          static_cast<int>(part[static_cast<std::size_t>(cell)]);
    edge_cut = objval;
  }
  MPI_Bcast(&status, 1, MPI_INT, 0, comm);
  if (status != METIS_OK)
    throw std::runtime_error("METIS_PartGraphKway failed (status " + std::to_string(status) + ")");
  MPI_Bcast(owner.data(), static_cast<int>(ncells), MPI_INT, 0, comm);
  MPI_Bcast(&edge_cut, 1, MPI_LONG_LONG, 0, comm);

  std::ostringstream what;
  if (nranks == 1)
    what << "1 METIS part (" << ncells << " cells)";
  else
    what << nranks << " METIS k-way parts of " << ncells << " cells (weighted edge cut " << edge_cut
         << ")";
  return Decomposition(std::move(owner), nranks, what.str());
}

template Decomposition metis_decomposition<1>(MPI_Comm, const CellGrid<1>&,
                                              const std::vector<Vec<1>>&, const std::vector<int>&);
template Decomposition metis_decomposition<2>(MPI_Comm, const CellGrid<2>&,
                                              const std::vector<Vec<2>>&, const std::vector<int>&);
template Decomposition metis_decomposition<3>(MPI_Comm, const CellGrid<3>&,
                                              const std::vector<Vec<3>>&, const std::vector<int>&);

template Decomposition slab_decomposition<1>(MPI_Comm, const CellGrid<1>&,
                                             const std::vector<Vec<1>>&, const std::vector<int>&,
                                             int);
template Decomposition slab_decomposition<2>(MPI_Comm, const CellGrid<2>&,
                                             const std::vector<Vec<2>>&, const std::vector<int>&,
                                             int);
template Decomposition slab_decomposition<3>(MPI_Comm, const CellGrid<3>&,
                                             const std::vector<Vec<3>>&, const std::vector<int>&,
                                             int);

}  // namespace hybridsph
