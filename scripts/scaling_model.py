#!/usr/bin/python3
"""The cluster-scale estimate of docs/scaling.md: communication share and memory per rank for
N particles on P ranks, from a measured per-particle cost and measured halo volumes.

    scripts/scaling_model.py --tp SECONDS [--exchanges K] [--allreduces A] [--bytes-per-ghost B]
                             [--alpha S] [--per-message S] [--peer S] [--bandwidth B_PER_S]
                             [--rebuild-every R] [--skin F]

Model (one time step, 3D, compact subdomains of n = N/P particles, all faces interior):
  ghosts per rank   G = 6 s n^(2/3) + 12 s^2 n^(1/3) + 8 s^3, s = 2 (1 + skin) particle spacings
                    (the halo ships whole cells of edge (1 + skin) x support, support = 2 dx)
  compute           T_comp = n * tp            (tp: seconds per particle-step on one core)
  communication     T_comm = K (alpha + per_message * 26)      point-to-point ghost refreshes
                           + A alpha log2 P                    allreductions (dt, diagnostics,
                                                               Verlet check, counters)
                           + (alpha log2 P + peer P) / R       migration (Alltoall + Alltoallv)
                                                               at each Verlet rebuild
                           + G bytes_per_ghost / bandwidth     volume
  share             T_comm / (T_comp + T_comm)  (no overlap of communication and compute)
  memory per rank   bytes_per_particle (n + G) + bytes_per_cell N / particles_per_cell
                    (the cell -> rank map, the halo's per-cell targets and the neighbour bins
                    span the whole grid on every rank)
"""
import argparse
import math


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--tp", type=float, required=True, help="s per particle-step, one core")
    ap.add_argument("--exchanges", type=int, default=2, help="ghost refreshes per step")
    ap.add_argument("--allreduces", type=int, default=6, help="allreductions per step")
    ap.add_argument("--bytes-per-ghost", type=float, default=128.0, help="per ghost per step")
    ap.add_argument("--alpha", type=float, default=2e-6, help="network latency [s]")
    ap.add_argument("--per-message", type=float, default=5e-7, help="cost per message [s]")
    ap.add_argument("--peer", type=float, default=2e-7, help="Alltoallv cost per peer [s]")
    ap.add_argument("--bandwidth", type=float, default=1e9, help="per-rank bytes/s off-node")
    ap.add_argument("--rebuild-every", type=float, default=25.0, help="steps per Verlet rebuild")
    ap.add_argument("--skin", type=float, default=0.2, help="Verlet skin [support radii]")
    ap.add_argument("--bytes-per-particle", type=float, default=1007.0)
    ap.add_argument("--bytes-per-cell", type=float, default=40.0)
    a = ap.parse_args()
    s = 2.0 * (1.0 + a.skin)
    particles_per_cell = s ** 3
    print("| N | ranks | particles/rank | ghosts/rank | compute [ms/step] | comm [ms/step] "
          "| comm share | memory/rank [GB] | of which grid [GB] |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for N in (1e6, 1e8, 1e9):
        for P in (64, 256, 1024, 4096):
            n = N / P
            G = 6 * s * n ** (2 / 3) + 12 * s * s * n ** (1 / 3) + 8 * s ** 3
            t_comp = n * a.tp
            lg = math.log2(P)
            t_comm = (a.exchanges * (a.alpha + a.per_message * 26) + a.allreduces * a.alpha * lg
                      + (a.alpha * lg + a.peer * P) / a.rebuild_every
                      + G * a.bytes_per_ghost / a.bandwidth)
            grid = a.bytes_per_cell * N / particles_per_cell
            mem = a.bytes_per_particle * (n + G) + grid
            print(f"| {N:.0e} | {P} | {n:.3g} | {G:.3g} | {1e3 * t_comp:.3g} | {1e3 * t_comm:.3g} "
                  f"| {100 * t_comm / (t_comp + t_comm):.0f} % | {mem / 1e9:.3g} | {grid / 1e9:.3g} |")


if __name__ == "__main__":
    main()
