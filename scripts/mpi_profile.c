/* A PMPI interposer that counts what a run sends (docs/scaling.md, "3D dam break, 1 -> 2
 * ranks"): per MPI call type, the calls, the bytes handed to MPI and the wall and thread-CPU
 * seconds spent inside. Load-independent except for the seconds. Build and use:
 *
 *   mpicc -O2 -shared -fPIC scripts/mpi_profile.c -o /tmp/libmpi_profile.so
 *   HYBRIDSPH_MPI_PROFILE=/tmp/prof mpirun -np 2 -x LD_PRELOAD=/tmp/libmpi_profile.so \
 *       -x HYBRIDSPH_MPI_PROFILE build/release/hybridsph CASE ...
 *
 * writes /tmp/prof.RANK.json at MPI_Finalize. Counts only between MPI_Pcontrol(1) and
 * MPI_Pcontrol(0) (hybridsph brackets its step loop so: set-up, the summary and snapshots'
 * own traffic before the loop are left out), everything if MPI_Pcontrol is never called.
 * Not part of the solver's build (scripts/bench_ranks.py --profile builds and uses it). */
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

enum {
  kAllreduce,
  kIsend,
  kIrecv,
  kWaitall,
  kAlltoall,
  kAlltoallv,
  kBcast,
  kBarrier,
  kReduce,
  kAllgather,
  kOther,
  kCount
};
static const char* kNames[kCount] = {"Allreduce", "Isend",     "Irecv", "Waitall",
                                     "Alltoall",  "Alltoallv", "Bcast", "Barrier",
                                     "Reduce",    "Allgather", "other"};
static long long calls[kCount];
static long long bytes[kCount];
static double wall[kCount], cpu[kCount];
static int counting = 1;
static double loop_cpu, loop_wall, cpu_at_start, wall_at_start; /* inside the bracket */

static double cpu_now(void) {
  struct timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}
static long long size_of(MPI_Datatype type, int count) {
  int s = 0;
  PMPI_Type_size(type, &s);
  return (long long)s * count;
}
#define TIMED(kind, nbytes, call)    \
  do {                               \
    if (!counting) return call;      \
    const double w0 = PMPI_Wtime();  \
    const double c0 = cpu_now();     \
    const int rc = call;             \
    wall[kind] += PMPI_Wtime() - w0; \
    cpu[kind] += cpu_now() - c0;     \
    ++calls[kind];                   \
    bytes[kind] += (nbytes);         \
    return rc;                       \
  } while (0)

int MPI_Allreduce(const void* s, void* r, int n, MPI_Datatype t, MPI_Op op, MPI_Comm c) {
  TIMED(kAllreduce, size_of(t, n), PMPI_Allreduce(s, r, n, t, op, c));
}
int MPI_Isend(const void* b, int n, MPI_Datatype t, int d, int tag, MPI_Comm c, MPI_Request* q) {
  TIMED(kIsend, size_of(t, n), PMPI_Isend(b, n, t, d, tag, c, q));
}
int MPI_Irecv(void* b, int n, MPI_Datatype t, int s, int tag, MPI_Comm c, MPI_Request* q) {
  TIMED(kIrecv, size_of(t, n), PMPI_Irecv(b, n, t, s, tag, c, q));
}
int MPI_Waitall(int n, MPI_Request* q, MPI_Status* st) {
  TIMED(kWaitall, 0, PMPI_Waitall(n, q, st));
}
int MPI_Alltoall(const void* s, int sn, MPI_Datatype st, void* r, int rn, MPI_Datatype rt,
                 MPI_Comm c) {
  TIMED(kAlltoall, size_of(st, sn), PMPI_Alltoall(s, sn, st, r, rn, rt, c));
}
int MPI_Alltoallv(const void* s, const int* sn, const int* sd, MPI_Datatype st, void* r,
                  const int* rn, const int* rd, MPI_Datatype rt, MPI_Comm c) {
  int p = 1;
  PMPI_Comm_size(c, &p);
  long long total = 0;
  for (int k = 0; k < p; ++k) total += sn[k];
  TIMED(kAlltoallv, size_of(st, (int)total), PMPI_Alltoallv(s, sn, sd, st, r, rn, rd, rt, c));
}
int MPI_Bcast(void* b, int n, MPI_Datatype t, int root, MPI_Comm c) {
  TIMED(kBcast, size_of(t, n), PMPI_Bcast(b, n, t, root, c));
}
int MPI_Barrier(MPI_Comm c) {
  TIMED(kBarrier, 0, PMPI_Barrier(c));
}
int MPI_Reduce(const void* s, void* r, int n, MPI_Datatype t, MPI_Op op, int root, MPI_Comm c) {
  TIMED(kReduce, size_of(t, n), PMPI_Reduce(s, r, n, t, op, root, c));
}
int MPI_Allgather(const void* s, int sn, MPI_Datatype st, void* r, int rn, MPI_Datatype rt,
                  MPI_Comm c) {
  TIMED(kAllgather, size_of(st, sn), PMPI_Allgather(s, sn, st, r, rn, rt, c));
}

int MPI_Pcontrol(const int level, ...) {
  static int started = 0;
  if (level > 0 && !started) { /* what came before the first bracket is not counted */
    started = 1;
    for (int k = 0; k < kCount; ++k) calls[k] = bytes[k] = 0, wall[k] = cpu[k] = 0.0;
  }
  if (level > 0) {
    cpu_at_start = cpu_now();
    wall_at_start = PMPI_Wtime();
  } else if (counting) {
    loop_cpu += cpu_now() - cpu_at_start;
    loop_wall += PMPI_Wtime() - wall_at_start;
  }
  counting = level > 0;
  return MPI_SUCCESS;
}

int MPI_Finalize(void) {
  const char* prefix = getenv("HYBRIDSPH_MPI_PROFILE");
  if (prefix) {
    int rank = 0;
    PMPI_Comm_rank(MPI_COMM_WORLD, &rank);
    char path[4096];
    snprintf(path, sizeof path, "%s.%d.json", prefix, rank);
    FILE* f = fopen(path, "w");
    if (f) {
      double mpi_cpu = 0.0;
      for (int k = 0; k < kCount; ++k) mpi_cpu += cpu[k];
      /* busy_cpu: the bracket's thread CPU outside MPI calls, this rank's own work */
      fprintf(f,
              "{\"rank\": %d, \"process_cpu\": %.6f, \"loop_cpu\": %.6f, \"loop_wall\": %.6f, "
              "\"mpi_cpu\": %.6f, \"busy_cpu\": %.6f",
              rank, (double)clock() / CLOCKS_PER_SEC, loop_cpu, loop_wall, mpi_cpu,
              loop_cpu - mpi_cpu);
      for (int k = 0; k < kCount; ++k)
        fprintf(f, ", \"%s\": {\"calls\": %lld, \"bytes\": %lld, \"wall\": %.6f, \"cpu\": %.6f}",
                kNames[k], calls[k], bytes[k], wall[k], cpu[k]);
      fprintf(f, "}\n");
      fclose(f);
    }
  }
  return PMPI_Finalize();
}
