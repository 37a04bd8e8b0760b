#!/usr/bin/env python3
"""Stability checks (issue 11, label `stability`; issue 10 item 4, "walls that hold").

Runs one hard case with one method as a user runs it (mpiexec -n RANKS hybridsph CASE --set ...)
and checks, from summary.json:
  finite     the run completed (the watchdog finds no non-finite value, no escaped particle)
             and removed no fluid outside the domain (summary.json "removed": a splash that
             leaves the box is removed and the run goes on, but these domains are tall enough
             that none should);
  contained  walls.min_wall_distance, the smallest signed distance of any fluid particle to a
             walled face of the domain over every step, in dx (src/simulation.cpp,
             Simulation::wall_gap), is at least --min-gap;
  energy     energy.max_rise, the largest E(t) - E(0) of the booked total energy over every
             step, is at most --energy-fraction of |E(0)| (gravity measured from y = 0, the
             floor face).
Prints one "[stability]" line with the measured numbers (docs/method.md, "Walls", quotes them).
--measure prints without asserting (the tables of docs/method.md are made with it).
--known-failure CHECK LO HI (a registered known failure; tests/CMakeLists.txt): the check
CHECK (contained: the min face distance in dx; energy: max rise / |E(0)|) asserts instead that
its figure lies in its measured band [LO, HI]; the other checks run as usual.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", required=True)
    ap.add_argument("--case", required=True)
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--set", action="append", default=[], help="key=value (repeatable)")
    ap.add_argument("--min-gap", type=float, default=0.25)
    ap.add_argument("--energy-fraction", type=float, default=0.01)
    ap.add_argument("--measure", action="store_true")
    ap.add_argument("--label", default="")
    ap.add_argument("--known-failure", nargs=3, action="append", default=[],
                    metavar=("CHECK", "LO", "HI"),
                    help="contained|energy: assert the figure in [LO, HI] instead of the bound")
    ap.add_argument("mpiexec", nargs="*")
    a = ap.parse_args()
    mpiexec = a.mpiexec or ["mpiexec", "--oversubscribe"]
    with tempfile.TemporaryDirectory(prefix="hybridsph_stability_") as out:
        cmd = mpiexec + ["-n", str(a.ranks), a.binary, a.case, "--output", out, "--overwrite",
                         "--quiet"]
        for s in a.set:
            cmd += ["--set", s]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        try:
            with open(os.path.join(out, "summary.json")) as f:
                j = json.load(f)
        except (OSError, ValueError):
            print(proc.stdout, proc.stderr, file=sys.stderr)
            print(f"[stability] {a.label}: no summary (exit {proc.returncode})")
            return 1
    walls = j.get("walls", {})
    gap = walls.get("min_wall_distance")
    gap = -math.inf if gap is None else gap
    pgap = walls.get("min_wall_particle_distance")
    e = j["energy"]
    e0, rise = e["initial_total"], e["max_rise"]
    frac = rise / abs(e0) if e0 else math.inf
    c = j.get("counters", {})
    guard = c.get("wall_repulsion_pairs", {}).get("total", 0)
    print(f"[stability] {a.label} {os.path.basename(a.case)} {' '.join(a.set)}: status {j['status']}"
          f" t {j['time']:.4g} s steps {j['steps']}; min face distance {gap:.4g} dx at t "
          f"{walls.get('min_wall_distance_time', math.nan):.4g} s; min wall-particle distance "
          f"{pgap if pgap is not None else math.nan:.4g} dx; energy E0 {e0:.6g} J max rise "
          f"{rise:.4g} J ({100 * frac:.3g} % of |E0|) at t {e['max_rise_time']:.4g} s; max density"
          f" error {100 * j['max_density_error']:.3g} %; wall-repulsion pairs {guard:g} (pair-steps); wall "
          f"{j['wall_seconds']:.1f} s" + (f"; {j.get('status_reason', '')}" if j['status'] !=
                                           'completed' else ""))
    if a.measure:
        return 0
    bands = {}
    for check, lo, hi in a.known_failure:
        if check not in ("contained", "energy"):
            ap.error(f"--known-failure: no check {check!r} (contained, energy)")
        bands[check] = (float(lo), float(hi))
    ok = True
    if j["status"] != "completed":
        print(f"FAIL finite: the run {j['status']}: {j.get('status_reason', '')}")
        ok = False
    removed = j.get("removed", {}).get("fluid", 0)
    if removed:
        print(f"FAIL finite: {removed} fluid particles left the domain and were removed "
              f"({100 * j['removed']['mass_share']:.3g} % of the fluid mass)")
        ok = False
    if "contained" in bands:
        ok = in_band("contained", "min face distance [dx]", gap, bands["contained"]) and ok
    elif not gap >= a.min_gap:
        print(f"FAIL contained: min face distance {gap:.4g} dx < {a.min_gap} dx")
        ok = False
    if "energy" in bands:
        ok = in_band("energy", "max rise / |E0|", frac, bands["energy"]) and ok
    elif not frac <= a.energy_fraction:
        print(f"FAIL energy: max rise {rise:.4g} J = {100 * frac:.3g} % of |E0| > "
              f"{100 * a.energy_fraction:.3g} %")
        ok = False
    return 0 if ok else 1


def in_band(check, what, value, band):
    """A known failure's figure against its measured band (prints PASS/FAIL)."""
    lo, hi = band
    if lo <= value <= hi:
        print(f"PASS {check} (known failure): {what} {value:.4g} in its measured band [{lo:g}, {hi:g}]")
        return True
    print(f"FAIL {check} (known failure): {what} {value:.4g} outside its measured band "
          f"[{lo:g}, {hi:g}] (the figure moved: if the check now passes, make it an ordinary test)")
    return False


if __name__ == "__main__":
    sys.exit(main())
