#include "redistribute.hpp"

#include "collective.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <numeric>

namespace hybridsph::io {
namespace {

std::vector<int> exclusive_scan(const std::vector<int>& counts) {
  std::vector<int> offsets(counts.size(), 0);
  std::exclusive_scan(counts.begin(), counts.end(), offsets.begin(), 0);
  return offsets;
}

std::vector<int> scaled(const std::vector<int>& counts, int factor) {
  std::vector<int> out(counts.size());
  std::transform(counts.begin(), counts.end(), out.begin(), [&](int c) { return c * factor; });
  return out;
}

Block block_of(std::int64_t global_count, int nranks, int rank) {
  const std::int64_t begin = rank * global_count / nranks;
  return {begin, (rank + 1) * global_count / nranks - begin};
}

/// The rank whose block holds `id`: the largest r with r*N/P <= id.
int owner_of(std::int64_t id, std::int64_t global_count, int nranks) {
  return static_cast<int>(((id + 1) * nranks - 1) / global_count);
}

/// Local rows sorted by destination rank, with the values of all fields packed per row.
struct SendBuffer {
  std::vector<int> rows;  ///< per destination rank
  std::vector<std::int64_t> id;
  std::vector<double> values;  ///< rows x row_width
};

SendBuffer pack_by_destination(const SnapshotGroup& group, int nranks) {
  const std::size_t nlocal = group.id.size();
  const auto width = static_cast<std::size_t>(row_width(group));
  SendBuffer out;
  out.rows.assign(static_cast<std::size_t>(nranks), 0);
  std::vector<int> dest(nlocal);
  for (std::size_t i = 0; i < nlocal; ++i) {
    dest[i] = owner_of(group.id[i], group.global_count, nranks);
    ++out.rows[static_cast<std::size_t>(dest[i])];
  }
  std::vector<int> cursor = exclusive_scan(out.rows);
  out.id.resize(nlocal);
  out.values.resize(nlocal * width);
  for (std::size_t i = 0; i < nlocal; ++i) {
    const auto slot = static_cast<std::size_t>(cursor[static_cast<std::size_t>(dest[i])]++);
    out.id[slot] = group.id[i];
    double* row = out.values.data() + slot * width;
    for (const auto& field : group.fields) {
      const auto nc = static_cast<std::size_t>(field.ncomp);
      row = std::copy_n(field.data.begin() + static_cast<std::ptrdiff_t>(i * nc), nc, row);
    }
  }
  return out;
}

/// Puts received rows into block order; `rows_from[s]` rows came from rank s.
void place_rows(const SnapshotGroup& group, const std::vector<std::int64_t>& ids,
                const std::vector<double>& values, const std::vector<int>& rows_from,
                BlockRows& out) {
  const auto width = static_cast<std::size_t>(row_width(group));
  std::size_t k = 0;
  for (std::size_t source = 0; source < rows_from.size(); ++source) {
    for (int n = 0; n < rows_from[source]; ++n, ++k) {
      const auto row = static_cast<std::size_t>(ids[k] - out.block.begin);
      if (out.rank[row] >= 0) {
        out.error = fmt::format("group '{}': id {} passed more than once", group.name, ids[k]);
        return;
      }
      out.id[row] = ids[k];
      out.rank[row] = static_cast<std::int32_t>(source);
      const double* in = values.data() + k * width;
      for (std::size_t f = 0; f < group.fields.size(); ++f) {
        const auto nc = static_cast<std::size_t>(group.fields[f].ncomp);
        std::copy_n(in, nc, out.fields[f].begin() + static_cast<std::ptrdiff_t>(row * nc));
        in += nc;
      }
    }
  }
}

}  // namespace

int row_width(const SnapshotGroup& group) {
  int width = 0;
  for (const auto& field : group.fields) width += field.ncomp;
  return width;
}

BlockRows redistribute(MPI_Comm comm, const SnapshotGroup& group) {
  const int nranks = comm_size(comm);
  const int width = row_width(group);
  BlockRows out;
  out.block = block_of(group.global_count, nranks, comm_rank(comm));
  const auto count = static_cast<std::size_t>(out.block.count);

  // One rank: its rows are the block, placed straight from the group (no send buffer: one
  // copy of the group besides the group itself; measured with valgrind massif on the 3D dam
  // break, the snapshot was the peak of the heap once the pair lists shrank, issue 8).
  if (nranks == 1) {
    agree(comm, group.id.size() == count
                    ? std::string()
                    : fmt::format("group '{}': {} rows arrived for the ids [{}, {}): ids are "
                                  "missing or passed more than once",
                                  group.name, group.id.size(), out.block.begin,
                                  out.block.begin + out.block.count));
    out.id.assign(count, -1);
    out.rank.assign(count, -1);
    for (const auto& field : group.fields)
      out.fields.emplace_back(count * static_cast<std::size_t>(field.ncomp), 0.0);
    for (std::size_t i = 0; i < count; ++i) {
      const auto row = static_cast<std::size_t>(group.id[i] - out.block.begin);
      if (out.rank[row] >= 0) {
        out.error = fmt::format("group '{}': id {} passed more than once", group.name, group.id[i]);
        return out;
      }
      out.id[row] = group.id[i];
      out.rank[row] = 0;
      for (std::size_t f = 0; f < group.fields.size(); ++f) {
        const auto nc = static_cast<std::size_t>(group.fields[f].ncomp);
        std::copy_n(group.fields[f].data.begin() + static_cast<std::ptrdiff_t>(i * nc), nc,
                    out.fields[f].begin() + static_cast<std::ptrdiff_t>(row * nc));
      }
    }
    return out;
  }

  // The send buffer lives only until the rows arrived, and the block is allocated after it:
  // at most two copies of the group besides the group itself (memory, issue 8).
  std::vector<std::int64_t> ids;
  std::vector<double> values;
  std::vector<int> recv_rows(static_cast<std::size_t>(nranks), 0);
  {
    SendBuffer send = pack_by_destination(group, nranks);
    MPI_Alltoall(send.rows.data(), 1, MPI_INT, recv_rows.data(), 1, MPI_INT, comm);
    const std::int64_t received = std::accumulate(recv_rows.begin(), recv_rows.end(), 0LL);
    agree(comm, received == out.block.count
                    ? std::string()
                    : fmt::format("group '{}': {} rows arrived for the ids [{}, {}): ids are "
                                  "missing or passed more than once",
                                  group.name, received, out.block.begin,
                                  out.block.begin + out.block.count));
    const std::vector<int> send_off = exclusive_scan(send.rows);
    const std::vector<int> recv_off = exclusive_scan(recv_rows);
    ids.resize(count);
    MPI_Alltoallv(send.id.data(), send.rows.data(), send_off.data(), MPI_INT64_T, ids.data(),
                  recv_rows.data(), recv_off.data(), MPI_INT64_T, comm);
    values.resize(count * static_cast<std::size_t>(width));
    MPI_Alltoallv(send.values.data(), scaled(send.rows, width).data(),
                  scaled(send_off, width).data(), MPI_DOUBLE, values.data(),
                  scaled(recv_rows, width).data(), scaled(recv_off, width).data(), MPI_DOUBLE,
                  comm);
  }
  out.id.assign(count, -1);
  out.rank.assign(count, -1);
  for (const auto& field : group.fields)
    out.fields.emplace_back(count * static_cast<std::size_t>(field.ncomp), 0.0);
  place_rows(group, ids, values, recv_rows, out);
  return out;
}

}  // namespace hybridsph::io
