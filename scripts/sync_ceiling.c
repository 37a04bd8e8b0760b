/* What strong scaling the machine itself allows a solver that synchronises as often as
 * hybridsph's DFSPH (docs/benchmarks.md, "Issue 8, 2026-12-22 (02:35-05:35 UTC)"): a job of
 * perfectly balanced, fixed work cut into passes, each pass a pair-loop-like sweep over this
 * rank's share of the particles followed by what a DFSPH pass sends, one halo exchange with
 * each neighbouring rank (a slab: ranks r - 1 and r + 1) and one 3-integer MPI_Allreduce. With
 * no imbalance, no extra work on more ranks and a fixed message size, 1 -> N rank efficiency
 * below 100 % is the machine's: cores that run at different speeds, time slices lost to other
 * guests of the host, and the latency of the exchange. Build and run (scripts/bench.py
 * --ceiling does both, interleaved with the solver's own runs):
 *
 *   mpicc -O2 scripts/sync_ceiling.c -o /tmp/sync_ceiling
 *   taskset -c 0 mpirun -np 1 /tmp/sync_ceiling [PARTICLES PASSES NEIGHBOURS HALO_BYTES SWEEPS]
 *   taskset -c 0,1 mpirun -np 2 /tmp/sync_ceiling [...]
 *
 * prints one line of JSON: the ranks, the wall seconds of the passes (MPI_Wtime, the slowest
 * rank), the busy seconds of the busiest and of the least busy rank (wall time outside MPI) and
 * a checksum (it keeps the compiler from dropping the sweeps). Defaults: the 3D
 * dam break, 96,350 particles, 2,600 passes (88 DFSPH steps of ~30 synchronisations each, to
 * t = 0.1 s), 30 neighbours per particle, 64 KiB per halo message, 1 sweep per pass. With few
 * particles and several sweeps per pass (e.g. 4000 2600 30 65536 24: the same work, all of it
 * in the cores' own caches) it tells the cores' and the host's share from the memory's. Not
 * part of the solver's build. */
#include <mpi.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const long particles = argc > 1 ? atol(argv[1]) : 96350;
  const long passes = argc > 2 ? atol(argv[2]) : 2600;
  const int neighbours = argc > 3 ? atoi(argv[3]) : 30;
  const long halo = argc > 4 ? atol(argv[4]) : 65536;
  const int sweeps = argc > 5 ? atoi(argv[5]) : 1;

  /* This rank's share of the particles, a position-like value each and a neighbour list of
   * lattice-like offsets (a cell row and plane away), as the solver's sorted storage has. */
  const long lo = particles * rank / size, hi = particles * (rank + 1) / size, n = hi - lo;
  double* x = malloc((size_t)n * sizeof(double));
  double* y = malloc((size_t)n * sizeof(double));
  int32_t* list = malloc((size_t)n * neighbours * sizeof(int32_t));
  const long row = 27, plane = 27 * 54;
  for (long i = 0; i < n; ++i) {
    x[i] = (double)((lo + i) % 1000) * 1e-3;
    for (int k = 0; k < neighbours; ++k) {
      const long off = (k % 3 - 1) + (k / 3 % 3 - 1) * row + (k / 9 % 3 - 1) * plane + k / 27;
      long j = i + off;
      if (j < 0) j += n;
      if (j >= n) j -= n;
      list[i * neighbours + k] = (int32_t)j;
    }
  }
  char* send = calloc((size_t)halo, 1);
  char* recv = calloc((size_t)halo * 2, 1);

  double busy = 0.0, checksum = 0.0;
  MPI_Barrier(MPI_COMM_WORLD);
  const double start = MPI_Wtime();
  for (long pass = 0; pass < passes; ++pass) {
    const double t0 = MPI_Wtime();
    double local = 0.0;
    for (int sweep = 0; sweep < sweeps; ++sweep)
      for (long i = 0; i < n; ++i) {
        double s = 0.0;
        const int32_t* l = list + i * neighbours;
        for (int k = 0; k < neighbours; ++k) s += (x[i] - x[l[k]]) * (x[i] + x[l[k]]);
        y[i] = s;
        local += s;
      }
    double* swap = x; /* the next pass reads this one's result, as a Jacobi sweep does */
    x = y;
    y = swap;
    for (long i = 0; i < n; ++i) x[i] = x[i] * 1e-3 + 0.5;
    busy += MPI_Wtime() - t0;
    MPI_Request req[4];
    int nreq = 0;
    if (rank > 0) {
      MPI_Irecv(recv, (int)halo, MPI_BYTE, rank - 1, 0, MPI_COMM_WORLD, &req[nreq++]);
      MPI_Isend(send, (int)halo, MPI_BYTE, rank - 1, 0, MPI_COMM_WORLD, &req[nreq++]);
    }
    if (rank + 1 < size) {
      MPI_Irecv(recv + halo, (int)halo, MPI_BYTE, rank + 1, 0, MPI_COMM_WORLD, &req[nreq++]);
      MPI_Isend(send, (int)halo, MPI_BYTE, rank + 1, 0, MPI_COMM_WORLD, &req[nreq++]);
    }
    MPI_Waitall(nreq, req, MPI_STATUSES_IGNORE);
    int64_t sums[3] = {(int64_t)(local * 1e6), 1, 0};
    MPI_Allreduce(MPI_IN_PLACE, sums, 3, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
    checksum += (double)sums[0];
  }
  double wall = MPI_Wtime() - start, busy_max = busy, busy_min = busy;
  MPI_Allreduce(MPI_IN_PLACE, &wall, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, &busy_max, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, &busy_min, 1, MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
  if (rank == 0)
    printf(
        "{\"ranks\": %d, \"wall\": %.6f, \"busy_max\": %.6f, \"busy_min\": %.6f, "
        "\"checksum\": %.17g}\n",
        size, wall, busy_max, busy_min, checksum);
  free(x);
  free(y);
  free(list);
  free(send);
  free(recv);
  MPI_Finalize();
  return 0;
}
