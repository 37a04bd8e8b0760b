#!/usr/bin/python3
"""ctest label `convergence` (issue 11, item 3): errors against exact answers fall with
resolution, and the iterative solvers meet their density targets at every step. Each check
runs the binary as a user does (2 ranks), reads summary.json and the last snapshot, and asserts
a number stated here with its source. A failing physics check is never loosened: it fails, and
tests/convergence/CMakeLists.txt registers it as a known failure, which asserts its measured
number in a band (--known-failure LO HI).

    check_convergence.py CHECK [--full] --binary BIN -- MPIEXEC...
    CHECK: sod | hydrostatic | taylor_green | density_targets

The references (exact Riemann solution, Taylor-Green decay) are those of scripts/sphrun.py,
which scripts/atlas.py uses too; the Riemann solver there is checked against the star state of
data/reference/README.md before any comparison.
"""
import argparse
import json
import math
import os
import shutil
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import numpy as np  # noqa: E402

import sphrun  # noqa: E402

FAILURES = []


def check(ok, what):
    print(("PASS " if ok else "FAIL ") + what, flush=True)
    if not ok:
        FAILURES.append(what)


def run(args, case, sets, tmp):
    r = sphrun.run(case, sets, ranks=2, tmp=tmp, nice=False, binary=args.binary, mpiexec=args.mpiexec)
    if not r.ok:
        check(False, f"run of {os.path.basename(case)} {sets}: exit {r.rc}, {r.err}")
        return None
    return r


def order(h, e):
    return sphrun.fit_order(h, e)


def errors(args, key, n, compute):
    """The errors of the n runs of `key` (compute(i): run i's error, None if it failed), or None.

    A check split over ctest entries (tests/convergence/CMakeLists.txt): --run I computes run I
    only, stores its error in --results DIR (if given) and returns None (no comparison in this
    part); --results DIR without --run reads every run's error from DIR. Otherwise all are
    computed here."""
    path = lambda i: os.path.join(args.results, f"{key}_{i}.json")  # noqa: E731
    if args.run is not None:
        if args.results:
            os.makedirs(args.results, exist_ok=True)
            if os.path.exists(path(args.run)):
                os.remove(path(args.run))
        if args.run >= n:
            check(False, f"{key}: --run {args.run}, but only {n} runs")
            return None
        e = compute(args.run)
        if e is not None and args.results:
            with open(path(args.run), "w") as f:
                json.dump({"error": e}, f)
        return None
    out = []
    for i in range(n):
        if args.results:
            try:
                with open(path(i)) as f:
                    out.append(json.load(f)["error"])
                continue
            except (OSError, ValueError, KeyError):
                check(False, f"{key}: no error of run {i} in {args.results} (its entry failed or "
                      "did not run)")
                return None
        e = compute(i)
        if e is None:
            return None
        out.append(e)
    return out


# Sod -------------------------------------------------------------------------------------------
# Bound: observed order >= 0.8 in L1(rho) for the classical flavour (issue 11, "Sod L1 falls with
# resolution at an observed order of at least 0.8"). For scale: the SWIFT/SPHENIX anchor of the
# same issue, 3.02e-3 -> 7.15e-4 from k = 1 to 8, is an order of log(3.02/0.715)/log(8) = 0.69
# overall and 0.82 / 0.64 / 0.61 per doubling (first-order-in-h shocks and contacts, Price 2012
# JCP 231, 759, section 5), so 0.8 is demanding for fine resolutions.
SOD_MIN_ORDER = 0.8


def sod(args, tmp):
    P = __import__("atlas").Sod(argparse.Namespace(quick=not args.full))
    ks = [1, 2, 4, 8] if args.full else [1, 2, 4]

    def compute(i):
        k = ks[i]
        case, sets = P.case_and_sets(k, tmp)
        r = run(args, case, sets + ["method.flavour=classical"], tmp)
        if r is None:
            return None
        e, _ = P.metrics(r, k)
        print(f"  k = {k}: L1(rho) = {e:.4g} (anchor {P.anchor[k]:.3g})")
        sphrun.cleanup(r)
        return e

    errs = errors(args, "sod", len(ks), compute)
    if errs is None:
        return
    p = order([1 / k for k in ks], errs)
    check(all(b < a for a, b in zip(errs, errs[1:])), f"Sod L1 falls at every refinement: {errs}")
    check(p >= SOD_MIN_ORDER, f"Sod observed order {p:.3f} >= {SOD_MIN_ORDER} (issue 11)")


# Hydrostatic tank --------------------------------------------------------------------------------
# Exact: p = rho0 g (H - y) (hydrostatics). Asserted: the rms error over the particles with a
# full neighbourhood (scripts/atlas.py, Tank) falls at every refinement, for each method listed.
# Stated bound: the finest run's error is below the coarsest's, strictly at each step (no tolerance:
# a consistent method's error falls with h). Settle 1 s (fast) / 2 s (full, issue 11's "long
# settle").
def hydrostatic(args, tmp):
    P = __import__("atlas").Tank(argparse.Namespace(quick=not args.full))
    for method in args.methods.split(","):
        def compute(i):
            dx = P.resolutions()[i]
            case, sets = P.case_and_sets(dx, tmp)
            r = run(args, case, sets + sphrun.LIQUID[method], tmp)
            if r is None:
                return None
            e, _ = P.metrics(r, dx)
            print(f"  {method} dx = {dx:.4g}: rms pressure error / (rho0 g H) = {e:.4g}")
            sphrun.cleanup(r)
            return e

        errs = errors(args, f"hydrostatic_{method}", len(P.resolutions()), compute)
        if errs is None:
            continue
        seq = (" -> ".join(f"{e:.3g}" for e in errs)
               + f" (order {order(P.resolutions(), errs):.2f})")
        if args.known_failure:
            # The figure: the largest ratio of an error to the coarser one's (below 1 when the
            # error falls at every refinement, the ordinary check).
            lo, hi = args.known_failure
            rise = max(b / a for a, b in zip(errs, errs[1:]))
            check(lo <= rise <= hi,
                  f"known failure: hydrostatic error of {method}, largest ratio of an error to "
                  f"the coarser one's {rise:.3g} in its measured band [{lo:g}, {hi:g}]: {seq}"
                  + ("" if lo <= rise <= hi else " (the figure moved: if the error now falls at "
                     "every refinement, make it an ordinary test)"))
        else:
            check(all(b < a for a, b in zip(errs, errs[1:])),
                  f"hydrostatic error of {method} falls at every refinement: {seq}")


# Taylor-Green ---------------------------------------------------------------------------------
# Exact: amplitude U exp(-8 pi^2 nu t / L^2) (Taylor & Green 1937; the 2D solution of the
# Navier-Stokes equations). Asserted: |A / A_exact - 1| at t = 0.25 s falls at every refinement.
def taylor_green(args, tmp):
    P = __import__("atlas").TaylorGreen(argparse.Namespace(quick=not args.full))
    for method in args.methods.split(","):
        def compute(i):
            n = P.resolutions()[i]
            case, sets = P.case_and_sets(n, tmp)
            r = run(args, case, sets + sphrun.LIQUID[method] + P.extra_sets(method), tmp)
            if r is None:
                return None
            e, ex = P.metrics(r, n)
            print(f"  {method} {n} x {n}: A = {ex['A']:.4g}, exact {ex['A_exact']:.4g}, error {e:.4g}")
            sphrun.cleanup(r)
            return e

        errs = errors(args, f"taylor_green_{method}", len(P.resolutions()), compute)
        if errs is None:
            continue
        check(all(b < a for a, b in zip(errs, errs[1:])),
              f"Taylor-Green decay error of {method} falls at every refinement: "
              + " -> ".join(f"{e:.3g}" for e in errs))


# Density targets -------------------------------------------------------------------------------
# The targets are the methods' own stopping rules (docs/case-file.md, method): PCISPH iterates
# until max |rho* - rho0| / rho0 <= method.density_error (default 0.01; Solenthaler & Pajarola
# 2009); DFSPH until the average (rho* - rho0) / rho0 <= method.density_error (default 1e-4) and
# the average dt (D rho / Dt) / rho0 <= method.divergence_error (default 1e-3; Bender & Koschier
# 2015/2017). "At every step": the per-step counters' max over the run (summary.json counters,
# pcisph_density_error, dfsph_density_error, dfsph_divergence_error) stays at or below the target.
TARGETS = {
    "pcisph": {"pcisph_density_error": 0.01},
    "dfsph": {"dfsph_density_error": 1e-4, "dfsph_divergence_error": 1e-3},
}


def density_targets(args, tmp):
    cases = [(os.path.join(ROOT, "cases", "dam_break_2d.yaml"),
              [f"resolution.dx={1 / 18 if not args.full else 1 / 50!r}", f"time.end={0.4 if not args.full else 0.6}",
               "output.interval=0"]),
             (os.path.join(ROOT, "cases", "hydrostatic_2d.yaml"),
              [f"resolution.dx={0.5 / 15 if not args.full else 0.5 / 40!r}", f"time.end={0.3 if not args.full else 2.0}",
               "output.interval=0"])]
    runs = [(method, targets, case, sets) for method, targets in TARGETS.items()
            for case, sets in cases]
    if args.run is not None and args.run >= len(runs):
        check(False, f"density_targets: --run {args.run}, but only {len(runs)} runs")
    for i, (method, targets, case, sets) in enumerate(runs):
        if args.run is not None and i != args.run:
            continue
        r = run(args, case, sets + sphrun.LIQUID[method], tmp)
        if r is None:
            continue
        c = r.summary["counters"]
        for key, target in targets.items():
            if key not in c:
                check(False, f"{method} on {os.path.basename(case)}: no counter {key} in summary.json")
                continue
            check(c[key]["max"] <= target,
                  f"{method} on {os.path.basename(case)}: {key} max over {r.summary['steps']} steps "
                  f"{c[key]['max']:.3g} <= target {target:g} (mean {c[key]['mean']:.3g})")
        its = {k: v["max"] for k, v in c.items() if "iterations" in k}
        print(f"  iterations (max per step): {its}")
        sphrun.cleanup(r)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("check", choices=["sod", "hydrostatic", "taylor_green", "density_targets"])
    ap.add_argument("--full", action="store_true")
    ap.add_argument("--binary", required=True)
    ap.add_argument("--methods", default="wcsph")
    ap.add_argument("--run", type=int, help="run only the I-th run of the check (a split check's "
                    "part; with --results, its error is stored there)")
    ap.add_argument("--results", help="a split check's errors, one file per run: written by "
                    "--run, read by the comparison (no --run)")
    ap.add_argument("--known-failure", nargs=2, type=float, metavar=("LO", "HI"),
                    help="hydrostatic, a registered known failure (tests/CMakeLists.txt): assert "
                    "the largest ratio of an error to the coarser one's in [LO, HI] instead of "
                    "'falls at every refinement'")
    argv = sys.argv[1:]
    cut = argv.index("--") if "--" in argv else len(argv)
    args = ap.parse_args(argv[:cut])
    args.mpiexec = argv[cut + 1:] or ["mpirun", "--oversubscribe"]
    sphrun.check_riemann()
    tmp = tempfile.mkdtemp(prefix=f"hybridsph_conv_{args.check}_")
    try:
        globals()[args.check](args, tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if FAILURES:
        print(f"{len(FAILURES)} check(s) failed")
        sys.exit(1)
    print("all checks passed")


if __name__ == "__main__":
    main()
