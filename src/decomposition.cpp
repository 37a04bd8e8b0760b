#include "hybridsph/decomposition.hpp"

#include <metis.h>

#include <algorithm>
#include <array>
#include <cmath>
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
  // The cells in slab order: layer after layer along `axis`, within a layer row by row, rows
  // along the other axis with fewer cells (`minor`), stacked along the one with more (`major`).
  int major = -1, minor = -1;
  for (int k = 0; k < D; ++k) {
    if (k == axis) continue;
    if (major < 0 || grid.n(k) > grid.n(major)) {
      minor = major;
      major = k;
    } else if (minor < 0) {
      minor = k;
    }
  }
  if (major >= 0 && minor >= 0 && grid.n(minor) > grid.n(major)) std::swap(major, minor);
  const std::int64_t per_layer = grid.size() / layers;
  auto position = [&](const std::array<int, D>& c) {  // in slab order
    std::int64_t in_layer = 0;
    if (major >= 0) in_layer = c[major];
    if (minor >= 0) in_layer = in_layer * grid.n(minor) + c[minor];
    return static_cast<std::int64_t>(c[axis]) * per_layer + in_layer;
  };

  std::vector<long long> count(static_cast<std::size_t>(layers), 0);
  std::vector<std::array<int, D>> coords(local_positions.size());
  for (std::size_t i = 0; i < local_positions.size(); ++i) {
    coords[i] = grid.coords(grid.owning_cell(local_positions[i]));
    count[static_cast<std::size_t>(coords[i][axis])] += local_work.empty() ? 1 : local_work[i];
  }
  MPI_Allreduce(MPI_IN_PLACE, count.data(), layers, MPI_LONG_LONG, MPI_SUM, comm);
  const long long total = std::accumulate(count.begin(), count.end(), 0LL);

  // Rank r starts where the cumulative work (in slab order) comes nearest to r/P of the total:
  // first the layer that holds that point, then, from the work of that layer's cells, the cell
  // within it. A cut through whole layers only is off by up to a layer's work (one layer of
  // the 3D dam break's column holds ~9 % of the fluid: 1.09-1.11 times the mean on one of two
  // ranks, docs/scaling.md); within a layer it is off by a cell's.
  std::vector<int> cut_layer(static_cast<std::size_t>(nranks), 0);
  std::vector<long long> before(static_cast<std::size_t>(nranks), 0);  // work of earlier layers
  std::vector<int> slot(static_cast<std::size_t>(layers), -1);         // boundary layer -> slot
  int slots = 0;
  {
    long long cumulative = 0;
    int l = 0;
    for (int r = 1; r < nranks; ++r) {
      const double target = static_cast<double>(total) * r / nranks;
      while (l < layers - 1 && static_cast<double>(cumulative + count[l]) <= target)
        cumulative += count[l++];
      cut_layer[r] = l;
      before[r] = cumulative;
      if (slot[l] < 0) slot[l] = slots++;
    }
  }
  std::vector<long long> cell_work(static_cast<std::size_t>(slots * per_layer), 0);
  for (std::size_t i = 0; i < local_positions.size(); ++i) {
    const int s = slot[static_cast<std::size_t>(coords[i][axis])];
    if (s < 0) continue;
    cell_work[static_cast<std::size_t>(s * per_layer + position(coords[i]) % per_layer)] +=
        local_work.empty() ? 1 : local_work[i];
  }
  if (slots > 0)
    MPI_Allreduce(MPI_IN_PLACE, cell_work.data(), static_cast<int>(cell_work.size()), MPI_LONG_LONG,
                  MPI_SUM, comm);
  // first[r]: the slab-order position of rank r's first cell; every rank keeps at least one.
  const std::int64_t cells = grid.size();
  std::vector<std::int64_t> first(static_cast<std::size_t>(nranks) + 1, 0);
  first[static_cast<std::size_t>(nranks)] = cells;
  for (int r = 1; r < nranks; ++r) {
    const double target = static_cast<double>(total) * r / nranks;
    const int l = cut_layer[r];
    const long long* w = cell_work.data() + slot[l] * per_layer;
    long long cumulative = before[r];
    std::int64_t best = 0;
    double best_miss = std::abs(static_cast<double>(cumulative) - target);
    for (std::int64_t k = 0; k < per_layer; ++k) {
      cumulative += w[k];
      const double miss = std::abs(static_cast<double>(cumulative) - target);
      if (miss < best_miss) {
        best_miss = miss;
        best = k + 1;
      }
    }
    first[r] = std::clamp(static_cast<std::int64_t>(l) * per_layer + best, first[r - 1] + 1,
                          cells - (nranks - r));
  }
  std::vector<int> owner(static_cast<std::size_t>(cells));
  for (std::int64_t cell = 0; cell < cells; ++cell) {
    const std::int64_t at = position(grid.coords(cell));
    owner[static_cast<std::size_t>(cell)] =
        static_cast<int>(std::upper_bound(first.begin(), first.end(), at) - first.begin()) - 1;
  }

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
  // The work is divided by `scale` where its sum would overflow METIS's 32-bit weights (the
  // measured work is ~80 units per fluid particle, docs/scaling.md): a common factor does not
  // change the partition's balance, only rounds it.
  constexpr long long kPerParticle = 16;
  // A quarter of the 32-bit range for the scaled work, as much for the cells' own weight and
  // rounding: the vertex weights sum to at most half of it.
  constexpr long long kHalf = std::numeric_limits<idx_t>::max() / 4;
  if ((kPerParticle + 1) * ncells > kHalf)
    throw std::invalid_argument("too many cells for METIS's 32-bit weights");
  const long long scale = std::max(1LL, (kPerParticle * (total + 1) + kHalf - 1) / kHalf);
  for (long long& c : count) c = (c + scale - 1) / scale;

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
