#!/usr/bin/python3
"""The cluster-scale estimate of docs/scaling.md: communication share and memory per rank for
N particles on P ranks, from a measured per-particle cost and measured halo volumes.

    scripts/scaling_model.py [--tp SECONDS] [--bytes-per-ghost B] [--alpha S] [--peer S]
                             [--bandwidth B_PER_S] [--exchanges K]

Model (one time step, 3D, cubic subdomains of n = N/P particles, all faces interior):
  ghosts per rank   G = 6 s n^(2/3) + 12 s^2 n^(1/3) + 8 s^3   (halo s particle spacings thick:
                    one cell of edge >= support = 2 dx, s = 2)
  compute           T_comp = n * tp            (tp: seconds per particle-step on one core)
  communication     T_comm = K * (alpha * log2 P + peer * P) + G * bytes_per_ghost / bandwidth
                    (K exchanges a step, each an MPI_Alltoall of counts and an MPI_Alltoallv:
                    log P latency rounds plus a per-peer cost, since Alltoallv visits every rank)
  share             T_comm / (T_comp + T_comm)
  memory per rank   bytes_per_particle * (n + G) + bytes_per_cell * N / particles_per_cell
                    (the cell -> rank map, the halo's per-cell targets and the neighbour bins
                    span the whole grid on every rank)
"""
import argparse
import math


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--tp", type=float, required=True, help="s per particle-step, one core")
    ap.add_argument("--bytes-per-ghost", type=float, default=128.0)
    ap.add_argument("--alpha", type=float, default=2e-6, help="network latency [s]")
    ap.add_argument("--peer", type=float, default=2e-7, help="Alltoallv cost per peer [s]")
    ap.add_argument("--bandwidth", type=float, default=1e9, help="per-rank bytes/s off-node")
    ap.add_argument("--exchanges", type=int, default=3, help="halo exchanges per step")
    ap.add_argument("--bytes-per-particle", type=float, default=1400.0)
    ap.add_argument("--bytes-per-cell", type=float, default=40.0)
    ap.add_argument("--particles-per-cell", type=float, default=8.0)
    a = ap.parse_args()
    s = 2.0
    print("| N | ranks | particles/rank | ghosts/rank | compute [ms/step] | comm [ms/step] "
          "| comm share | memory/rank [GB] | of which grid [GB] |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for N in (1e6, 1e8, 1e9):
        for P in (64, 256, 1024, 4096):
            n = N / P
            G = 6 * s * n ** (2 / 3) + 12 * s * s * n ** (1 / 3) + 8 * s ** 3
            t_comp = n * a.tp
            t_lat = a.exchanges * (a.alpha * math.log2(P) + a.peer * P)
            t_bw = G * a.bytes_per_ghost / a.bandwidth
            t_comm = t_lat + t_bw
            grid = a.bytes_per_cell * N / a.particles_per_cell
            mem = a.bytes_per_particle * (n + G) + grid
            print(f"| {N:.0e} | {P} | {n:.3g} | {G:.3g} | {1e3 * t_comp:.3g} | {1e3 * t_comm:.3g} "
                  f"| {100 * t_comm / (t_comp + t_comm):.0f} % | {mem / 1e9:.3g} | {grid / 1e9:.3g} |")


if __name__ == "__main__":
    main()
