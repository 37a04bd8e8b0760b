#!/usr/bin/env python3
"""The paper's claims per liquid method and reading (issue 7, docs/method.md "Liquid readings"):
runs the 2D dam break (cases/dam_break_2d.yaml, dx 0.04 m unless --dx, to T = 2, t = 0.4516 s)
at several CFL factors on 2 ranks and prints, per method and CFL factor:
  - whether the run survives ("blows up": the run aborts, or the total booked energy rises above
    its initial value by more than 1 %, or the max density error exceeds 10 %);
  - the clamped fraction per step (mean, max) against the paper's "at most 20 %";
  - the share of the step time of the clamp / pressure solver phase, and PCISPH's or the
    projection's iterations per step;
  - the heat booked against the mechanical (kinetic + potential + gravity) energy lost;
  - the cost in wall microseconds per particle-step (this 2-core shared machine: indicative).
Usage: scripts/liquid_claims.py [--cfl 0.25,0.5,1,2] [--dx 0.04] [--methods NAME=SET ...]
"""
import argparse
import json
import shutil
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BINARY = os.path.join(ROOT, "build", "release", "hybridsph")
METHODS = {
    "wcsph": ["method.type=wcsph"],
    "pcisph": ["method.type=pcisph"],
    "hybrid paper": ["method.type=hybrid", "method.reading=paper"],
    "hybrid eos": ["method.type=hybrid", "method.reading=eos"],
    "hybrid projection": ["method.type=hybrid", "method.reading=projection"],
}
SOLVER_PHASES = ("clamp", "pcisph", "projection", "density+tait", "density(newmark)+eos",
                 "potential", "core+cohesion", "pressure-force")


def run(sets, cfl, dx, ranks):
    out = tempfile.mkdtemp(prefix="hybridsph_claims_")
    cmd = ["mpirun", "-np", str(ranks), BINARY, os.path.join(ROOT, "cases", "dam_break_2d.yaml"),
           "--output", out]
    for s in sets + [f"time.cfl={cfl}", f"resolution.dx={dx}", "time.end=0.4516",
                     "output.interval=0"]:
        cmd += ["--set", s]
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    p = subprocess.run(["nice"] + cmd, capture_output=True, text=True, env=env)
    summary = os.path.join(out, "summary.json")
    if p.returncode != 0 or not os.path.exists(summary):
        shutil.rmtree(out, ignore_errors=True)
        return None, (p.stderr.strip().splitlines() or ["?"])[-1]
    with open(summary) as f:
        data = json.load(f)
    shutil.rmtree(out, ignore_errors=True)
    return data, ""


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--cfl", default="0.25,0.5,1,2")
    ap.add_argument("--dx", type=float, default=0.04)
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--only", default="", help="comma-separated method names")
    args = ap.parse_args()
    if not os.path.exists(BINARY):
        sys.exit("no release build")
    names = [n for n in METHODS if not args.only or n in args.only.split(",")]
    print("| method | CFL | survives | steps | us / particle-step | clamped fraction mean / max |"
          " solver phases' share | iterations mean / max | heat / mechanical energy lost |"
          " max density error |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for name in names:
        for cfl in [float(c) for c in args.cfl.split(",")]:
            s, err = run(METHODS[name], cfl, args.dx, args.ranks)
            if s is None:
                print(f"| {name} | {cfl} | no ({err[:60]}) | | | | | | | |", flush=True)
                continue
            e = s["energy"]
            mech_lost = e["initial_total"] - (e["total"] - e["heat"])
            survives = (e["total"] - e["initial_total"] <= 0.01 * abs(e["initial_total"])
                        and s["max_density_error"] <= 0.10)
            n = s["particles"]["fluid"] + s["particles"]["wall"]
            cost = 1e6 * s["wall_seconds"] / (n * s["steps"])
            c = s["counters"]
            clamp = (f"{c['clamp_fraction']['mean']:.3g} / {c['clamp_fraction']['max']:.3g}"
                     if "clamp_fraction" in c else "n/a")
            total = sum(t["mean"] for t in s["timers"].values())
            share = ", ".join(f"{k} {100 * t['mean'] / total:.0f} %"
                              for k, t in s["timers"].items() if k in SOLVER_PHASES)
            it = ""
            for key in ("pcisph_iterations", "projection_iterations"):
                if key in c:
                    it = f"{c[key]['mean']:.2f} / {c[key]['max']:.0f}"
            heat = f"{e['heat']:.4g} J / {mech_lost:.4g} J"
            print(f"| {name} | {cfl} | {'yes' if survives else 'no'} | {s['steps']} | {cost:.2f} |"
                  f" {clamp} | {share} | {it} | {heat} | {100 * s['max_density_error']:.2f} % |",
                  flush=True)


if __name__ == "__main__":
    main()
