#!/usr/bin/python3
"""Accuracy against cost, per method: runs the hydrostatic tank and the dam break with each
liquid method (wcsph, pcisph, hybrid) at equal resolution and prints a markdown table of
error measures and wall times (and writes it to docs/benchmarks.md with --write).

    scripts/compare_methods.py [--ranks N] [--tank-end T] [--dam-end T] [--write]

Needs a release build (scripts/build.sh) and numpy + h5py (Debian's python3-h5py). Timings
come from each run's summary.json; run it on a quiet machine and compare ratios within one
run of this script, never across machines.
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
METHODS = ["wcsph", "pcisph", "hybrid"]


def run(case, out, ranks, overrides):
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    cmd = ["mpirun", "--oversubscribe", "-np", str(ranks), BINARY, case, "--output", out, "--quiet", "--overwrite"]
    for o in overrides:
        cmd += ["--set", o]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        errors = [l for l in done.stderr.splitlines() if l.startswith("error")]
        return None, errors[0] if errors else "failed"
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f), None


def last_snapshot(out):
    return h5py.File(sorted(glob.glob(os.path.join(out, "snapshot_*.h5")))[-1], "r")


def tank_metrics(out, rho0=1000.0, g=9.81, dx=0.0125, support=2.6 * 0.0125):
    h = last_snapshot(out)
    x = h["fluid/position"][:]
    rho = h["fluid/density"][:]
    p = h["fluid/pressure"][:]
    top = x[:, 1].max()
    err = (rho - rho0) / rho0
    full = x[:, 1] < top - support
    bottom = x[:, 1] < 2 * dx
    p_ref = rho0 * g * (top - x[bottom, 1].mean())
    return {
        "max compression": err.max(),
        "max |err| (full neighbourhood)": np.abs(err[full]).max(),
        "bottom pressure error": (p[bottom].mean() - p_ref) / p_ref,
    }


def dam_front(out, width=1.0):
    """Surge front x / width at the last snapshot (largest x of fluid below 5 cm)."""
    h = last_snapshot(out)
    x = h["fluid/position"][:]
    low = x[:, 1] < 0.05
    return h.attrs["time"], x[low, 0].max() / width


def martin_moyce(T):
    """Measured surge front Z at T, interpolated (None when the reference data is missing)."""
    path = os.path.join(ROOT, "..", "shared", "reference", "dam_break_surge_front.csv")
    if not os.path.exists(path):
        return None
    rows = [l.strip().split(",") for l in open(path) if l[0] != "#" and l.startswith("martin")]
    data = sorted((float(r[2]), float(r[3])) for r in rows)
    return float(np.interp(T, [d[0] for d in data], [d[1] for d in data]))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--tank-end", type=float, default=0.5)
    ap.add_argument("--dam-end", type=float, default=0.3)
    ap.add_argument("--write", action="store_true", help="write docs/benchmarks.md")
    args = ap.parse_args()
    if not os.path.exists(BINARY):
        sys.exit("no release build: run scripts/build.sh first")
    tmp = tempfile.mkdtemp(prefix="hybridsph_compare_")
    lines = ["# Accuracy against cost, per method", "",
             f"Produced by `scripts/compare_methods.py --ranks {args.ranks} --tank-end {args.tank_end} "
             f"--dam-end {args.dam_end}` (release build, {args.ranks} ranks, this project's 2-core machine).", ""]

    lines += [f"## Hydrostatic tank (cases/hydrostatic_2d.yaml, t = {args.tank_end} s)", "",
              "| method | particles | steps | wall [s] | particle-steps/s | max compression | max abs error, full neighbourhood | bottom pressure error |",
              "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for m in METHODS:
        out = os.path.join(tmp, "tank_" + m)
        s, err = run(os.path.join(ROOT, "cases", "hydrostatic_2d.yaml"), out, args.ranks,
                     [f"method.type={m}", f"time.end={args.tank_end}", f"output.interval={args.tank_end}"])
        if s is None:
            lines.append(f"| {m} | failed: {err} | | | | | | |")
            continue
        t = tank_metrics(out)
        lines.append(f"| {m} | {s['particles']['fluid']} | {s['steps']} | {s['wall_seconds']:.1f} | "
                     f"{s['particle_steps_per_second']:.3g} | {100 * t['max compression']:.2f} % | "
                     f"{100 * t['max |err| (full neighbourhood)']:.2f} % | {100 * t['bottom pressure error']:+.1f} % |")

    lines += ["", f"## Dam break (cases/dam_break_2d.yaml, t = {args.dam_end} s)", "",
              "Surge front Z = x_front / a against Martin & Moyce (1952), T = t sqrt(2 g / a), a = 1 m "
              "(data/reference/dam_break_surge_front.csv).", "",
              "| method | steps | wall [s] | particle-steps/s | T | Z | Z measured | max density error | extra |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for m in METHODS:
        out = os.path.join(tmp, "dam_" + m)
        s, err = run(os.path.join(ROOT, "cases", "dam_break_2d.yaml"), out, args.ranks,
                     [f"method.type={m}", f"time.end={args.dam_end}", f"output.interval={args.dam_end}"])
        if s is None:
            lines.append(f"| {m} | failed: {err} | | | | | | | |")
            continue
        t, z = dam_front(out)
        T = t * np.sqrt(2 * 9.81)
        zm = martin_moyce(T)
        extra = ", ".join(f"{k} mean {v['mean']:.3g} max {v['max']:.3g}" for k, v in s["counters"].items()
                          if k in ("pcisph_iterations", "clamp_fraction"))
        lines.append(f"| {m} | {s['steps']} | {s['wall_seconds']:.1f} | {s['particle_steps_per_second']:.3g} | "
                     f"{T:.3f} | {z:.3f} | {zm if zm is None else round(zm, 3)} | "
                     f"{100 * s['max_density_error']:.2f} % | {extra} |")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.write:
        with open(os.path.join(ROOT, "docs", "benchmarks.md"), "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
