#!/usr/bin/python3
"""The stability map (issue 11): for each liquid method and hybrid reading, a grid of time step
(a multiple of the method's CFL step: 0.5, 1, 2, 4, 8) x support radius (1.5 .. 4 dx) on small
2D hard cases (cases/atlas/stab_*.yaml: the dam break's wall impact, a drop into a pool, a thin
sheet with few neighbours, a high-speed wall impact). Each cell is the watchdog's verdict
(exit status 3 and summary.json status "diverged": "diverged"; status "completed": "stable"),
with the max density error and the energy drift of the run. Writes docs/stability.md and
docs/stability_*.png (heat maps).

    scripts/stability_map.py [--quick] [--methods wcsph,dfsph] [--cases wall_impact,drop]

The step: time.dt fixed at m x dt_CFL, dt_CFL the method's CFL step of the fluid at rest at the
case's time.cfl = 0.25 (what `hybridsph CASE --validate` prints for that method and support;
for DFSPH, which has no sound speed, its dt_max = cfl h / v_ref), since time.cfl is capped at 1
(4 x 0.25) and 8 x needs a fixed step anyway. The support: kernel.support = s (cubic spline),
wall layers ceil(s - 1/2) so that the walls cover the support. Every run under `nice`, 1 rank.
"""
import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy as np  # noqa: E402

import sphrun  # noqa: E402
from sphrun import ROOT, LIQUID  # noqa: E402

CASES = ["wall_impact", "drop", "sheet", "fast_impact"]
MULTIPLES = [0.5, 1, 2, 4, 8]
SUPPORTS = [1.5, 2.0, 2.6, 3.0, 4.0]


def case_path(name):
    return os.path.join(ROOT, "cases", "atlas", f"stab_{name}.yaml")


def cell_sets(method, support):
    return list(LIQUID[method]) + [f"kernel.support={support}",
                                   f"walls.layers={max(1, math.ceil(support - 0.5))}"]


def cfl_step(case, sets):
    """The CFL step at rest that `--validate` reports ("dt: CFL 0.25, X s at rest")."""
    cmd = [sphrun.BINARY, case, "--validate"]
    for s in sets:
        cmd += ["--set", s]
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    m = re.search(r"dt: CFL [0-9.]+, ([0-9.eE+-]+) s at rest", p.stdout)
    if not m:
        return None, (p.stderr.strip().splitlines() or ["?"])[-1]
    return float(m.group(1)), ""


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--methods", default=",".join(LIQUID))
    ap.add_argument("--cases", default=",".join(CASES))
    ap.add_argument("--multiples", default=",".join(str(m) for m in MULTIPLES))
    ap.add_argument("--supports", default=",".join(str(s) for s in SUPPORTS))
    ap.add_argument("--json", default=os.path.join(tempfile.gettempdir(), "stability_map.json"))
    ap.add_argument("--from-json", default="", help="write the docs from an earlier run's rows")
    args = ap.parse_args()
    methods = args.methods.split(",")
    cases = args.cases.split(",")
    mults = [float(m) for m in args.multiples.split(",")]
    supports = [float(s) for s in args.supports.split(",")]
    t0 = time.monotonic()
    if args.from_json:
        with open(args.from_json) as f:
            rows = json.load(f)
        methods = list(dict.fromkeys(r["method"] for r in rows))
        cases = list(dict.fromkeys(r["case"] for r in rows))
    else:
        tmp = tempfile.mkdtemp(prefix="hybridsph_stability_")
        rows = []
        for case in cases:
            for method in methods:
                for s in supports:
                    sets = cell_sets(method, s)
                    dt0, err = cfl_step(case_path(case), sets)
                    for m in mults:
                        rec = {"case": case, "method": method, "support": s, "multiple": m, "dt_cfl": dt0}
                        if dt0 is None:
                            rec.update(verdict="refused", note=err[:120])
                        else:
                            r = sphrun.run(case_path(case), sets + [f"time.dt={m * dt0!r}", "output.interval=0"],
                                           ranks=1, tmp=tmp, timeout=300)
                            sm = r.summary or {}
                            status = sm.get("status")
                            if r.rc == 3 and status == "diverged":
                                verdict = "diverged"
                            elif r.rc == 0 and status == "completed":
                                verdict = "stable"
                            else:
                                verdict = f"failed (exit {r.rc})"
                            e = sm.get("energy", {})
                            drift = None
                            if e.get("initial_total"):
                                drift = (e["total"] - e["initial_total"]) / abs(e["initial_total"])
                            removed = (sm.get("removed") or {}).get("fluid", 0)
                            note = r.err[:160] if verdict != "stable" else ""
                            if removed:  # left through an open side (README): the box, not the method
                                note = f"{removed} fluid particles removed outside the domain; " + note
                            rec.update(verdict=verdict, rc=r.rc, steps=sm.get("steps"), time=sm.get("time"),
                                       max_density_error=sm.get("max_density_error"), energy_drift=drift,
                                       cpu=r.cpu, removed=removed, note=note)
                            sphrun.cleanup(r)
                        rows.append(rec)
                        with open(args.json, "w") as f:  # as it goes: a partial map can be written
                            json.dump(rows, f, indent=1)
                        print(f"{case:12s} {method:18s} H {s:3.1f} dx  dt x{m:<4g} {rec['verdict']:9s} "
                              f"rho err {rec.get('max_density_error')!s:.8} drift {rec.get('energy_drift')!s:.8} "
                              f"cpu {rec.get('cpu', 0):.1f}", flush=True)
        shutil.rmtree(tmp, ignore_errors=True)
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    write_docs(rows, methods, cases, mults, supports, time.monotonic() - t0, args)


def write_docs(rows, methods, cases, mults, supports, elapsed, args):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    def cell(case, method, s, m):
        for r in rows:
            if r["case"] == case and r["method"] == method and r["support"] == s and r["multiple"] == m:
                return r
        return None

    L = ["# The stability map", "",
         f"Made by `scripts/stability_map.py` ({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
         f"release build, 1 rank per cell under `nice`, this project's shared 2-core machine). Each "
         "cell is one run of a small 2D hard case (cases/atlas/stab_*.yaml) with the time step fixed "
         "at m x the method's CFL step of the fluid at rest (cfl 0.25, as `hybridsph CASE --validate` "
         "prints it for that method and support; DFSPH has no sound speed: its dt_max = cfl h / v_ref) "
         "and the cubic kernel's support radius H = s dx (wall layers ceil(s - 1/2)). Verdict: the "
         "watchdog's (exit status 3, summary.json status `diverged`: **D**; completed: stable, shown "
         "as the max density error in %). Energy drift = (E_end - E_0) / |E_0| of the booked total "
         "energy (kinetic + gravity + potential + heat). A fixed step overrides the step limits "
         "that come with the wall force, so beyond 1-2 x the CFL step the walls' stiff core decides "
         "many cells (docs/method.md, \"Walls\": \"A fixed step and the wall force\", with the "
         "cells checked with the force off).", "",
         "Expected neighbours at rest for the 2D square lattice (fluid sites strictly within H): "
         "s = 1.5: 8, 2.0: 12, 2.6: 20, 3.0: 28, 4.0: 48.", ""]
    L += ["## The paper's claims", "",
          "- Abstract (the paper, the Spanish paper): \"we obtain stable and realistic fluid "
          "simulation, even with higher time steps\"; stable \"even when the number of neighbouring "
          "particles is low\".",
          "- Conclusion 4: \"a stable and efficient model for a wide range of values ... confirmed by "
          "the results shown in Table 1. Of special interest is the range of the number of neighbouring "
          "particles in which we can operate and the time steps at which the system is stable.\"",
          "- Table 1 itself is not in the text we have (docs/paper.md: \"ranges of neighbour "
          "counts and time steps in which the model stays stable. The project measures its own.\"): "
          "no number of the paper can be compared cell by cell; the map below is that measurement.", ""]
    # Summary: where stability ends, per method.
    L += ["## Where each method's stability ends", "",
          "Largest stable multiple of the CFL step per support radius, over all four cases (a cell "
          "counts as stable only if every case is stable there; in brackets the cases that diverge "
          "first at the next multiple):", "",
          "| method | " + " | ".join(f"H = {s:g} dx" for s in supports) + " |",
          "| --- " * (len(supports) + 1) + "|"]
    ends = {}
    for method in methods:
        cells = []
        for s in supports:
            best, culprit = None, ""
            for m in mults:
                rs = [cell(c, method, s, m) for c in cases]
                if all(r and r["verdict"] == "stable" for r in rs):
                    best = m
                else:
                    culprit = ", ".join(c for c, r in zip(cases, rs) if not r or r["verdict"] != "stable")
                    break
            ends[(method, s)] = best
            cells.append(f"{'none' if best is None else f'{best:g} x'}" + (f" ({culprit})" if culprit else ""))
        L.append(f"| {method} | " + " | ".join(cells) + " |")
    L.append("")
    L += ["Reading the map: *stable* is the watchdog's verdict only (the run finished: no energy "
          "growth beyond its bound, no particle through a wall nor over the speed bound, nothing "
          "non-finite; fluid that left through an open side or over a wall is removed and the "
          "cell says how much); a stable cell can still be inaccurate, so each table shows the "
          "max density error and the energy drift. The watchdog's bounds are those of src/simulation.cpp (docs/running.md, \"Runs that fail\").", ""]
    L += ["Stable cells per method, out of the cells of the grid (all cases, supports and steps), "
          "and at the paper's claim \"even when the number of neighbouring particles is low\" "
          "(H <= 2 dx) and \"even with higher time steps\" (dt >= 2 x the CFL step):", "",
          "| method | stable, all cells | H <= 2 dx | dt >= 2 x CFL | H <= 2 dx and dt >= 2 x CFL |",
          "| --- | --- | --- | --- | --- |"]
    for method in methods:
        mine = [r for r in rows if r["method"] == method]

        def frac(sel):
            sel = list(sel)
            return f"{sum(r['verdict'] == 'stable' for r in sel)} / {len(sel)}"
        L.append(f"| {method} | {frac(mine)} | {frac(r for r in mine if r['support'] <= 2)} | "
                 f"{frac(r for r in mine if r['multiple'] >= 2)} | "
                 f"{frac(r for r in mine if r['support'] <= 2 and r['multiple'] >= 2)} |")
    L.append("")
    odd = [r for r in rows if r["verdict"] not in ("stable", "diverged")]
    if odd:
        L += ["Cells that ended neither completed nor diverged (a crash, not a verdict):", ""]
        L += [f"- {r['case']}, {r['method']}, H = {r['support']:g} dx, dt x {r['multiple']:g}: "
              f"{r['verdict']}: `{r.get('note', '')}`" for r in odd]
        L.append("")
    for case in cases:
        L += [f"## {case} (cases/atlas/stab_{case}.yaml)", "",
              "Max density error [%] of a stable run, **D** diverged (watchdog), energy drift in "
              "brackets [%]; \"N removed\": N fluid particles left the domain (removed, README).", "",
              "| method | H [dx] | " + " | ".join(f"dt x {m:g}" for m in mults) + " |",
              "| --- | --- " + "| --- " * len(mults) + "|"]
        for method in methods:
            for s in supports:
                cs = []
                for m in mults:
                    r = cell(case, method, s, m)
                    if r is None:
                        cs.append("")
                    elif r["verdict"] == "stable":
                        cs.append(f"{100 * r['max_density_error']:.2g} ({100 * r['energy_drift']:+.2g})"
                                  + (f", {r['removed']} removed" if r.get("removed") else ""))
                    elif r["verdict"] == "diverged":
                        t = r.get("time")
                        cs.append(f"**D**" + (f" t={t:.2g}" if t is not None else ""))
                    else:
                        cs.append(r["verdict"])
                L.append(f"| {method} | {s:g} | " + " | ".join(cs) + " |")
        L.append("")
    # Heat map: one panel per case, rows = method x support, columns = multiples.
    fig, axes = plt.subplots(1, len(cases), figsize=(3.2 * len(cases) + 1.5, 0.22 * len(methods) * len(supports) + 1.6),
                             sharey=True)
    axes = np.atleast_1d(axes)
    cmap = plt.get_cmap("viridis").copy()
    cmap.set_bad("#d62728")
    ylabels = [f"{m} H={s:g}" for m in methods for s in supports]
    for ax, case in zip(axes, cases):
        Z = np.full((len(ylabels), len(mults)), np.nan)
        txt = []
        for i, (method, s) in enumerate((m, s) for m in methods for s in supports):
            for j, m in enumerate(mults):
                r = cell(case, method, s, m)
                if r and r["verdict"] == "stable":
                    Z[i, j] = math.log10(max(r["max_density_error"], 1e-6))
                elif r:
                    txt.append((j, i, "D" if r["verdict"] == "diverged" else "x"))
        im = ax.imshow(np.ma.masked_invalid(Z), cmap=cmap, vmin=-4, vmax=0, aspect="auto")
        for j, i, t in txt:
            ax.text(j, i, t, ha="center", va="center", color="white", fontsize=6)
        ax.set_xticks(range(len(mults)))
        ax.set_xticklabels([f"{m:g}" for m in mults], fontsize=7)
        ax.set_xlabel("dt / dt_CFL", fontsize=8)
        ax.set_title(case, fontsize=9)
        for k in range(1, len(methods)):
            ax.axhline(k * len(supports) - 0.5, color="white", lw=1)
    axes[0].set_yticks(range(len(ylabels)))
    axes[0].set_yticklabels(ylabels, fontsize=6)
    cb = fig.colorbar(im, ax=axes.tolist(), shrink=0.8)
    cb.set_label("log10 max density error (stable); red D: diverged", fontsize=8)
    fig.savefig(os.path.join(ROOT, "docs", "stability_map.png"), dpi=110, bbox_inches="tight")
    plt.close(fig)
    L += ["![stability map](stability_map.png)", "",
          f"({len(rows)} cells; {sum(r.get('cpu') or 0 for r in rows) / 60:.1f} CPU minutes in all.)", ""]
    with open(os.path.join(ROOT, "docs", "stability.md"), "w") as f:
        f.write("\n".join(L) + "\n")


if __name__ == "__main__":
    main()
