#!/usr/bin/python3
"""Slabs vs METIS: load balance and halo volume of one case at several rank counts, as a
markdown table (the one in docs/scaling.md).

    scripts/decomposition_table.py [CASE] [--ranks 2,4,8] [--set key=value ...]

Default: cases/dam_break_3d.yaml, 20 steps. The numbers are counts, not timings, so
oversubscribed runs (more ranks than cores) measure them correctly:
  particles max/mean  the most loaded rank's particles over the mean, averaged over steps
                      (summary.json counters.rank_particles_max)
  ghosts              ghost copies made by the halo per step, summed over ranks (counters.ghosts)
  ghosts max rank     the most ghosts one rank receives per step (counters.rank_ghosts_max)
  MB sent / step      halo + migration + refresh traffic over all ranks (bytes_sent / steps)
  time max/mean       the run's timer-based load imbalance (noisy when oversubscribed)
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BINARY = os.path.join(ROOT, "build", "release", "hybridsph")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("case", nargs="?", default=os.path.join(ROOT, "cases", "dam_break_3d.yaml"))
    ap.add_argument("--ranks", default="2,4,8")
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--set", action="append", default=[], dest="overrides")
    args = ap.parse_args()
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for np_ in [int(r) for r in args.ranks.split(",")]:
            for kind in ("slabs", "metis"):
                out = os.path.join(tmp, f"{kind}_{np_}")
                cmd = ["mpirun", "--oversubscribe", "-n", str(np_), BINARY, args.case,
                       "--output", out, "--quiet", "--set", f"time.max_steps={args.steps}",
                       "--set", f"decomposition.type={kind}"]
                for o in args.overrides:
                    cmd += ["--set", o]
                print(" ".join(cmd), file=sys.stderr, flush=True)
                subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)
                with open(os.path.join(out, "summary.json")) as f:
                    s = json.load(f)
                c = s["counters"]
                n = s["particles"]["fluid"] + s["particles"]["wall"]
                # counters are recorded on steps 0..steps (the final evaluation included)
                evaluations = round(c["ghosts"]["total"] / c["ghosts"]["mean"])
                rows.append((np_, kind, c["rank_particles_max"]["mean"] / (n / np_),
                             c["ghosts"]["mean"], c["rank_ghosts_max"]["mean"],
                             s["bytes_sent"] / evaluations / 1e6, s["load_imbalance"],
                             s["decomposition"]))
                n_total = n
    print(f"{os.path.basename(args.case)}, {n_total} particles (fluid + wall), {args.steps} steps"
          + "".join(f", --set {o}" for o in args.overrides) + "\n")
    print("| ranks | decomposition | particles max/mean | ghosts (all ranks) | ghosts max rank "
          "| MB sent / step | time max/mean |")
    print("|---:|---|---:|---:|---:|---:|---:|")
    for np_, kind, imb, g, gmax, mb, tim, _ in rows:
        print(f"| {np_} | {kind} | {imb:.3f} | {g:.0f} | {gmax:.0f} | {mb:.2f} | {tim:.2f} |")
    print()
    for np_, kind, *_, what in rows:
        print(f"- {np_} ranks, {kind}: {what}")


if __name__ == "__main__":
    main()
