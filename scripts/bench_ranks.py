#!/usr/bin/python3
"""Strong scaling of one case: runs it on 1 .. N ranks (release build), prints wall time,
particle-steps per second, speed-up, communication share, load imbalance and whether the final
positions are bitwise identical to the 1-rank run, as a markdown table.

    scripts/bench_ranks.py [CASE] [--ranks 1,2] [--set key=value ...]

Timings come from each run's summary.json: run on a quiet machine and compare the ratios of
one invocation (more ranks than cores oversubscribe and measure nothing useful). A rank count
may repeat (--ranks 1,2,1,2) to see the spread; speed-up and efficiency are against the first run.
"""
import argparse
import glob
import json
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BINARY = os.path.join(ROOT, "build", "release", "hybridsph")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("case", nargs="?", default=os.path.join(ROOT, "cases", "dam_break_2d.yaml"))
    ap.add_argument("--ranks", default="1,2")
    ap.add_argument("--set", action="append", default=[], dest="overrides")
    args = ap.parse_args()
    if not os.path.exists(BINARY):
        sys.exit("no release build: run scripts/build.sh first")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    tmp = tempfile.mkdtemp(prefix="hybridsph_ranks_")
    rows, base_wall, base_x = [], None, None
    for run, n in enumerate(int(r) for r in args.ranks.split(",")):
        out = os.path.join(tmp, f"run{run}_np{n}")
        cmd = ["mpirun", "--oversubscribe", "-np", str(n), BINARY, args.case, "--output", out, "--quiet"]
        for o in args.overrides:
            cmd += ["--set", o]
        subprocess.run(cmd, env=env, check=True)
        s = json.load(open(os.path.join(out, "summary.json")))
        x = h5py.File(sorted(glob.glob(os.path.join(out, "snapshot_*.h5")))[-1], "r")["fluid/position"][:]
        if base_wall is None:
            base_wall, base_x = s["wall_seconds"], x
        rows.append(f"| {n} | {s['particles']['fluid'] + s['particles']['wall']} | {s['steps']} | "
                    f"{s['wall_seconds']:.1f} | {s['particle_steps_per_second']:.3g} | "
                    f"{base_wall / s['wall_seconds']:.2f} | {100 * base_wall / s['wall_seconds'] / n:.0f} % | {100 * s['communication_share']:.1f} % | "
                    f"{s['load_imbalance']:.3f} | {np.array_equal(x, base_x)} |")
    print(f"`scripts/bench_ranks.py {os.path.relpath(args.case, ROOT)} --ranks {args.ranks}"
          + "".join(f" --set {o}" for o in args.overrides) + "`\n")
    print("| ranks | particles | steps | wall [s] | particle-steps/s | speed-up | efficiency | communication | "
          "load imbalance | bitwise = 1 rank |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    print("\n".join(rows))


if __name__ == "__main__":
    main()
