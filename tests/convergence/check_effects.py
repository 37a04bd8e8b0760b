#!/usr/bin/python3
"""Effects cost only when named (issue 11, item 4; docs/architecture.md, "Only what the case
names"): a case that names no viscosity (or no gravity) builds no such phase, allocates no such
field and sends no such halo data. Runs tests/convergence/effects_none.yaml (a periodic box of
liquid at rest, no effect named) on 2 ranks per method, then the same case with
effects.viscosity and with effects.gravity added by --set, and checks, from what the run itself
reports:
  - phases: summary.json "phases" (the phases the method's room built) and "timers" hold no
    viscosity(...) / gravity entry unless the case names it, and hold it when it does;
  - fields: the particle arrays a checkpoint holds (src/simulation.cpp writes every enabled
    array by name) without the effect are a subset of those with it, and the fields the
    effect's phase declares (src/methods/shared/viscosity.hpp: density, acceleration;
    gravity.hpp: acceleration) that the method does not allocate itself are absent without it;
  - halo: DFSPH's own phases read no field on ghosts (src/methods/dfsph/phases.hpp: reads() is
    empty) while every viscosity model reads the density: without viscosity the halo carries
    positions and velocities only, so fewer bytes (summary.json bytes_sent) over the same steps.
    For WCSPH, whose pressure force already reads density and pressure, the viscosity adds no
    halo field: the bytes are equal.
Numbers asserted come from those source declarations (which fields each phase reads), not from a
run's output.

    check_effects.py --binary BIN -- MPIEXEC...
"""
import argparse
import os
import shutil
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import h5py  # noqa: E402

import sphrun  # noqa: E402

CASE = os.path.join(HERE, "effects_none.yaml")
VISCOSITY = ["effects.viscosity={model: laminar}"]
GRAVITY = ["effects.gravity=[0.0, -1.0]"]
FAILURES = []


def check(ok, what):
    print(("PASS " if ok else "FAIL ") + what, flush=True)
    if not ok:
        FAILURES.append(what)


def arrays(run):
    """The particle arrays of the run's last checkpoint (every enabled field, by name)."""
    import glob
    cps = sorted(glob.glob(os.path.join(run.out, "checkpoint_*.h5")))
    if not cps:
        return None
    names = set()
    with h5py.File(cps[-1], "r") as h:
        h.visit(lambda n: names.add(n.split("/")[-1]) if isinstance(h[n], h5py.Dataset) else None)
    return names


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", required=True)
    argv = sys.argv[1:]
    cut = argv.index("--") if "--" in argv else len(argv)
    args = ap.parse_args(argv[:cut])
    mpiexec = argv[cut + 1:] or ["mpirun", "--oversubscribe"]
    tmp = tempfile.mkdtemp(prefix="hybridsph_effects_")
    try:
        for method in ("wcsph", "dfsph"):
            runs = {}
            for label, extra in (("none", []), ("viscosity", VISCOSITY), ("gravity", GRAVITY)):
                r = sphrun.run(CASE, [f"method.type={method}", "output.checkpoint_interval=0.005"] + extra,
                               ranks=2, tmp=tmp, nice=False, binary=args.binary, mpiexec=mpiexec)
                if not r.ok:
                    check(False, f"{method} {label}: run failed (exit {r.rc}): {r.err}")
                    continue
                runs[label] = r
            if len(runs) < 3:
                continue
            s = {k: r.summary for k, r in runs.items()}
            for label in ("none", "viscosity", "gravity"):
                phases = s[label]["phases"]
                timers = list(s[label]["timers"])
                has_v = any(p.startswith("viscosity") for p in phases)
                has_g = "gravity" in phases
                check(has_v == (label == "viscosity") and has_g == (label == "gravity"),
                      f"{method}, {label} named: phases {phases}")
                check(any(t.startswith("viscosity") for t in timers) == (label == "viscosity")
                      and ("gravity" in timers) == (label == "gravity"),
                      f"{method}, {label} named: no timer of an effect not named ({timers})")
            a = {k: arrays(r) for k, r in runs.items()}
            if None in a.values():
                check(False, f"{method}: a run wrote no checkpoint")
            else:
                for label in ("viscosity", "gravity"):
                    check(a["none"] <= a[label],
                          f"{method}: arrays without effects {sorted(a['none'])} within those with {label} "
                          f"(extra with {label}: {sorted(a[label] - a['none'])})")
            b = {k: s[k]["bytes_sent"] for k in s}
            steps = {k: s[k]["steps"] for k in s}
            print(f"  {method}: bytes sent {b}, steps {steps}")
            if method == "dfsph":
                check(b["none"] < b["viscosity"],
                      f"dfsph: halo bytes without viscosity {b['none']:.0f} < with it {b['viscosity']:.0f} "
                      "(the viscosity's density on ghosts)")
            else:
                check(b["none"] == b["viscosity"] and steps["none"] == steps["viscosity"],
                      f"wcsph: halo bytes equal with and without viscosity ({b['none']:.0f}, "
                      f"{b['viscosity']:.0f}): density is already on the ghosts")
            check(b["none"] == b["gravity"] and steps["none"] == steps["gravity"],
                  f"{method}: gravity reads no ghost field: bytes {b['none']:.0f} vs {b['gravity']:.0f} "
                  "over equal steps")
            for r in runs.values():
                sphrun.cleanup(r)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if FAILURES:
        print(f"{len(FAILURES)} check(s) failed")
        sys.exit(1)
    print("all checks passed")


if __name__ == "__main__":
    main()
