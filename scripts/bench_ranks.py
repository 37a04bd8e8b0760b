#!/usr/bin/python3
"""Strong scaling of one case: runs it on 1 .. N ranks (release build), prints wall time,
particle-steps per second, speed-up, communication share, load imbalance and whether the final
positions are bitwise identical to the 1-rank run, as a markdown table.

    scripts/bench_ranks.py [CASE] [--ranks 1,2] [--set key=value ...] [--pin]
                           [--binary PATH] [--profile] [--phases] [--repeat N]

Timings come from each run's summary.json: run on a quiet machine and compare the ratios of
one invocation (more ranks than cores oversubscribe and measure nothing useful). A rank count
may repeat (--ranks 1,2,1,2) to see the spread; speed-up and efficiency are against the first run.
--repeat N runs the whole --ranks list N times, interleaved (1, 2, 1, 2, ...), and adds a table
per rank count: every run's wall time, min / median, and the efficiency against the first rank
count from the minima (the robust estimate on a shared host: other load only adds time) and
from the medians; with --profile also the busy CPU max/mean, min and median over the runs.

--pin runs as scripts/bench.py does: 1 rank on core 0, N ranks on cores 0..N-1 (taskset), with
OpenMPI's mpi_yield_when_idle for N > 1.

A second table holds what does not depend on the machine's load (docs/scaling.md, "3D dam
break, 1 -> 2 ranks"): per step, the pairs (summed over ranks) and the busiest rank's pairs
over the mean, fluid particles and ghosts, the bytes the halo sent; compute CPU seconds (the
thread CPU time of the sections that do not communicate: neighbour search and phases without
a collective inside; summary.json timers' cpu_max / cpu_mean) summed over ranks against the
first run, and the busiest rank's over the mean. With --profile, scripts/mpi_profile.c is
built (mpicc) and preloaded: collectives and point-to-point messages per step of the step
loop, per rank, and each rank's busy CPU seconds: the step loop's thread CPU time outside MPI
calls (a rank waiting for its peer busy-polls inside them), its own work whatever the load.
--phases adds each section's CPU seconds, max and mean over ranks.
"""
import argparse
import glob
import json
import os
import subprocess
import sys
import tempfile
from statistics import median

import h5py
import numpy as np

import sphrun

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BINARY = os.path.join(ROOT, "build", "release", "hybridsph")
PROFILER_SRC = os.path.join(ROOT, "scripts", "mpi_profile.c")
PROFILER = os.path.join(ROOT, "build", "mpi_profile.so")
# Sections that communicate or wait for other ranks (their CPU time includes busy-polling).
COMM = {"migrate", "halo", "halo-refresh", "integrate", "diagnostics", "output"}
# Phases with a halo refresh or a reduction inside (their CPU time includes waiting too).
WAITING = {"pcisph", "dfsph-divergence", "dfsph-density", "projection"}


def compute_cpu(s):
    """(max over ranks, mean over ranks) of the compute sections' thread CPU seconds."""
    t = s["timers"]
    names = [k for k in t if k not in COMM and k not in WAITING and "cpu_max" in t[k]]
    return sum(t[k]["cpu_max"] for k in names), sum(t[k]["cpu_mean"] for k in names), names


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("case", nargs="?", default=os.path.join(ROOT, "cases", "dam_break_2d.yaml"))
    ap.add_argument("--ranks", default="1,2")
    ap.add_argument("--set", action="append", default=[], dest="overrides")
    ap.add_argument("--binary", default=BINARY, help="the hybridsph binary (default: the release build)")
    ap.add_argument("--pin", action="store_true", help="taskset to cores 0..N-1, mpi_yield_when_idle")
    ap.add_argument("--profile", action="store_true", help="count MPI calls (scripts/mpi_profile.c)")
    ap.add_argument("--phases", action="store_true", help="per-section CPU seconds, max and mean")
    ap.add_argument("--repeat", type=int, default=1, help="runs of the --ranks list, interleaved")
    args = ap.parse_args()
    if not os.path.exists(args.binary):
        sys.exit("no release build: run scripts/build.sh first")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    profiler = sphrun.build_c(PROFILER_SRC, PROFILER, ["-shared", "-fPIC"]) if args.profile else None
    tmp = tempfile.mkdtemp(prefix="hybridsph_ranks_")
    rows, counts, phases = [], [], []
    base_wall = base_x = base_cpu = base_busy = None
    order = [int(r) for r in args.ranks.split(",")] * max(args.repeat, 1)
    walls, busy_balance = {}, {}  # per rank count, over the runs
    for run, n in enumerate(order):
        out = os.path.join(tmp, f"run{run}_np{n}")
        cmd, run_env = sphrun.pinned_mpirun(n, env) if args.pin else (["mpirun"], dict(env))
        cmd = cmd + ["--oversubscribe", "-np", str(n)]
        if profiler:
            run_env["HYBRIDSPH_MPI_PROFILE"] = os.path.join(out + "_mpi")
            cmd += ["-x", f"LD_PRELOAD={profiler}", "-x", "HYBRIDSPH_MPI_PROFILE"]
        cmd += [args.binary, args.case, "--output", out, "--quiet"]
        for o in args.overrides:
            cmd += ["--set", o]
        subprocess.run(cmd, env=run_env, check=True)
        s = json.load(open(os.path.join(out, "summary.json")))
        x = h5py.File(sorted(glob.glob(os.path.join(out, "snapshot_*.h5")))[-1], "r")["fluid/position"][:]
        cmax, cmean, names = compute_cpu(s)
        walls.setdefault(n, []).append(s["wall_seconds"])
        if base_wall is None:
            base_wall, base_x, base_cpu = s["wall_seconds"], x, cmean * n
        rows.append(f"| {n} | {s['particles']['fluid'] + s['particles']['wall']} | {s['steps']} | "
                    f"{s['wall_seconds']:.1f} | {s['particle_steps_per_second']:.3g} | "
                    f"{base_wall / s['wall_seconds']:.2f} | {100 * base_wall / s['wall_seconds'] / n:.0f} % | {100 * s['communication_share']:.1f} % | "
                    f"{s['load_imbalance']:.3f} | {np.array_equal(x, base_x)} |")
        c = s.get("counters", {})
        steps = max(s["steps"], 1)
        evals = c.get("pairs", {}).get("steps", steps + 1) or 1  # evaluations (steps + the last)

        def mean(key):
            return c[key]["total"] / evals if key in c else float("nan")
        pairs = mean("pairs")
        pairs_max = mean("rank_pairs_max") if n > 1 else pairs
        fluid_max = mean("rank_fluid_max") if n > 1 else s["particles"]["fluid"]
        mpi = ""
        if profiler:
            ranks = [json.load(open(f)) for f in sorted(glob.glob(out + "_mpi.*.json"))]
            coll = max(sum(r[k]["calls"] for k in ("Allreduce", "Alltoall", "Alltoallv", "Bcast",
                                                    "Barrier", "Reduce", "Allgather")) for r in ranks)
            p2p = max(r["Isend"]["calls"] for r in ranks)
            busy = [r["busy_cpu"] for r in ranks]
            busy_balance.setdefault(n, []).append(max(busy) / (sum(busy) / len(busy)))
            if base_busy is None:
                base_busy = sum(busy)
            mpi = (f" | {coll / steps:.2f} | {p2p / steps:.2f} | {sum(busy):.2f} | {sum(busy) / base_busy:.3f} | "
                   f"{max(busy) / (sum(busy) / len(busy)):.3f}")
        counts.append(f"| {n} | {s['decomposition']} | {pairs:.4g} | {pairs_max / (pairs / n):.3f} | "
                      f"{fluid_max / (s['particles']['fluid'] / n):.3f} | {mean('ghosts') if n > 1 else 0:.0f} | "
                      f"{mean('wall_ghosts') if n > 1 else 0:.0f} | {s['bytes_sent'] / steps / 1e6:.3f} | "
                      f"{cmean * n:.2f} | {cmean * n / base_cpu:.3f} | {cmax / cmean if cmean else 1:.3f}{mpi} |")
        if args.phases:
            phases.append(f"\n{n} rank(s), {s['steps']} steps:\n\n| section | CPU max [s] | CPU mean [s] | "
                          "wall max [s] |\n| --- | --- | --- | --- |")
            for k, v in s["timers"].items():
                phases.append(f"| {k}{'' if k in names else ' (waits)'} | {v.get('cpu_max', float('nan')):.3f} | "
                              f"{v.get('cpu_mean', float('nan')):.3f} | {v['max']:.3f} |")
    print(f"`scripts/bench_ranks.py {os.path.relpath(args.case, ROOT)} --ranks {args.ranks}"
          + "".join(f" --set {o}" for o in args.overrides) + (" --pin" if args.pin else "")
          + (" --profile" if args.profile else "") + (f" --repeat {args.repeat}" if args.repeat > 1 else "")
          + "`\n")
    print("| ranks | particles | steps | wall [s] | particle-steps/s | speed-up | efficiency | communication | "
          "load imbalance | bitwise = 1 rank |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    print("\n".join(rows))
    print("\nLoad-independent figures (per step; compute CPU over the whole run):\n")
    print("| ranks | decomposition | pairs | pairs max/mean | fluid max/mean | ghosts | of which walls | "
          "MB sent | compute CPU [s] (sum over ranks) | vs first run | compute CPU max/mean"
          + (" | collectives | messages sent (max rank) | busy CPU [s] (sum over ranks) | vs first run | "
             "busy CPU max/mean" if profiler else "") + " |")
    print("| --- " * (11 + (5 if profiler else 0)) + "|")
    print("\n".join(counts))
    if phases:
        print("\n".join(phases))
    if args.repeat > 1:
        first = order[0]
        print(f"\nRepeats ({args.repeat} runs of each rank count, interleaved; efficiency against "
              f"{first} rank(s)):\n")
        print("| ranks | wall [s] of each run, in order | min [s] | median [s] | min / median | "
              "efficiency from the minima | from the medians"
              + (" | busy CPU max/mean, each run | min | median" if busy_balance else "") + " |")
        print("| --- " * (7 + (3 if busy_balance else 0)) + "|")
        for n, w in walls.items():
            eff = lambda f: f"{100 * f(walls[first]) * first / (n * f(w)):.0f} %"
            row = (f"| {n} | {', '.join(f'{x:.2f}' for x in w)} | {min(w):.2f} | {median(w):.2f} | "
                   f"{min(w) / median(w):.3f} | {eff(min)} | {eff(median)}")
            if busy_balance:
                b = busy_balance[n]
                row += f" | {', '.join(f'{x:.3f}' for x in b)} | {min(b):.3f} | {median(b):.3f}"
            print(row + " |")


if __name__ == "__main__":
    main()
