#!/usr/bin/python3
"""The atlas (issue 11): what accuracy costs, per method, on reference problems with known
answers. Runs every method (wcsph, pcisph, dfsph, the hybrid readings eos / projection / paper;
the gas flavours on the compressible case) over at least three resolutions, and the iterative
solvers over their error targets, and writes docs/atlas.md (a table per problem, the observed
convergence order per method, the measured cost of each effect per particle-step) and
docs/atlas_*.png (error against core-seconds, one line per method, the Pareto front marked).

    scripts/atlas.py --quick          # a few minutes on the project's 2-core machine
    scripts/atlas.py                  # full mode: finer resolutions, 2 s settle, the 3D dam break
    scripts/atlas.py --only sod,tank  # a subset (docs are written only for a complete run
                                      # unless --write is given)

Problems (the reference in brackets):
  sod       Sod tube, equal masses, 400 k / 50 k particles [exact Riemann solution; anchor
            SWIFT/SPHENIX L1(rho) 3.02e-3 / 1.70e-3 / 1.09e-3 / 7.15e-4 for k = 1 / 2 / 4 / 8]
  dam2d     2D dam break, surge front [Martin & Moyce 1952, Koshizuka & Oka 1996]
  tank      hydrostatic tank after a settle [rho0 g (H - y)]
  tgv       2D Taylor-Green vortex, periodic [amplitude U exp(-8 pi^2 nu t / L^2)]
  poiseuille  start-up between plates, periodic x [series solution, Morris et al. 1997]
  dam3d     3D dam break (full mode only) [front: Martin & Moyce; density error]

Every run is one process tree on --ranks ranks (default 1), under `nice`; core-seconds are its
CPU seconds (user + sys, os.times of the children), wall seconds the run's own
summary.json figure. Needs a release build (build/release/hybridsph).
"""
import argparse
import math
import os
import shutil
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy as np  # noqa: E402

import sphrun  # noqa: E402
from sphrun import ROOT, LIQUID, GAS  # noqa: E402

CASES = os.path.join(ROOT, "cases")
G = 9.81

# Per liquid method, overrides needed where the case has no gravity or no free surface.
NO_CLAMP = {"wcsph": ["method.clamp_negative_pressure=false"]}


def liquid_methods(targets):
    """The liquid methods, plus the iterative solvers at other error targets when asked."""
    m = dict(LIQUID)
    if targets:
        # PCISPH's default min_iterations = 3 already meets its default 1 % on these cases
        # (docs: measured max error < 0.1 %): the looser target runs with min_iterations 1.
        m["pcisph eta=0.03 min1"] = ["method.type=pcisph", "method.density_error=0.03", "method.min_iterations=1"]
        m["pcisph eta=0.001"] = ["method.type=pcisph", "method.density_error=0.001"]
        for t in (1e-3, 1e-5):
            m[f"dfsph eta={t:g}"] = ["method.type=dfsph", f"method.density_error={t}"]
    return m


def base_name(method):
    return method.split(" eta=")[0]


# --- problems ----------------------------------------------------------------------------------

class Problem:
    key = ""
    title = ""
    error_name = ""
    reference = ""

    def __init__(self, args):
        self.args = args

    def methods(self):
        return liquid_methods(False)

    def resolutions(self):
        raise NotImplementedError

    def case_and_sets(self, res, tmp):
        raise NotImplementedError

    def metrics(self, run, res):
        raise NotImplementedError


class Sod(Problem):
    key, title = "sod", "Sod shock tube, equal masses (cases/sod_equal_mass.yaml)"
    error_name = "L1(rho)"
    reference = ("exact Riemann solution (Toro 2009 ch. 4, star state checked against "
                 "data/reference/README.md); L1 = mean |rho - rho_exact| over the particles "
                 "with |x| <= 0.5 at t = 0.15 (the anchor's norm)")
    anchor = {1: 3.02e-3, 2: 1.70e-3, 4: 1.09e-3, 8: 7.15e-4}

    def methods(self):
        return dict(GAS)

    def resolutions(self):
        return [1, 2, 4] if self.args.quick else [1, 2, 4, 8]

    # The gas room's tube (closed ends, adaptive h, masses rho dx / (the density a uniform chain
    # sums at the case's H = 2.1387 dx), so that both states start at their densities:
    # tests/physics/test_sod.cpp builds the same overrides). The mass scales as dx, 1/k.
    MASS_K1 = 0.001249809581831388  # cases/sod_equal_mass.yaml

    def case_and_sets(self, k, tmp):
        return os.path.join(CASES, "sod_equal_mass.yaml"), [
            f"resolution.dx={1 / (100 * k)!r}", f"fluid[0].dx={1 / (800 * k)!r}",
            f"fluid[0].mass={self.MASS_K1 / k!r}", f"fluid[1].mass={self.MASS_K1 / k!r}"]

    def h(self, k):
        return 1.0 / k

    def metrics(self, run, k):
        d = sphrun.read_group(run.snapshots()[-1])
        x, rho = d["position"][:, 0], d["density"]
        sel = np.abs(x) <= 0.5
        exact = sphrun.riemann_density(sphrun.SOD_L, sphrun.SOD_R, sphrun.SOD_GAMMA, x[sel] / d["time"])
        l1 = float(np.mean(np.abs(rho[sel] - exact)))
        return l1, {"anchor (SWIFT/SPHENIX)": self.anchor.get(k), "particles in |x| <= 0.5": int(sel.sum())}

    def label(self, k):
        return f"k = {k} ({400 * k} / {50 * k})"


class DamBreak2D(Problem):
    key, title = "dam2d", "2D dam break, surge front (cases/dam_break_2d.yaml)"
    error_name = "mean |Z - Z_MM|"
    reference = ("Martin & Moyce (1952), n^2 = 2 columns (both widths), T = t sqrt(2 g / a), Z = x_front / a, "
                 "a = 1 m; front = largest x of fluid below y = 0.05 m (as scripts/compare_methods.py), "
                 "sampled every 0.05 s and interpolated to the measured T <= T_end; Koshizuka & Oka (1996) "
                 "the same way in the extra column")

    def resolutions(self):
        return [1 / 12, 1 / 18, 1 / 25] if self.args.quick else [1 / 25, 1 / 36, 1 / 50]

    def end(self):
        return 0.4 if self.args.quick else 0.6

    def methods(self):
        return liquid_methods(True)

    def case_and_sets(self, dx, tmp):
        return os.path.join(CASES, "dam_break_2d.yaml"), [
            f"resolution.dx={dx!r}", f"time.end={self.end()}", "output.interval=0.05"]

    def h(self, dx):
        return dx

    def front(self, run, width=1.0, low=0.05):
        T, Z = [], []
        for s in run.snapshots():
            d = sphrun.read_group(s)
            x = d["position"]
            sel = x[:, 1] < low
            T.append(d["time"] * math.sqrt(2 * G / width))
            Z.append(x[sel, 0].max() / width if sel.any() else float("nan"))
        return np.array(T), np.array(Z)

    def metrics(self, run, dx, width=1.0, low=0.05):
        T, Z = self.front(run, width, low)
        ref = sphrun.surge_front_data()
        out = {}
        for src in ("martin_moyce_1952", "koshizuka_oka_1996"):
            pts = ref[src]
            pts = pts[(pts[:, 0] <= T.max()) & (pts[:, 0] > 0)]
            out[src] = float(np.mean(np.abs(np.interp(pts[:, 0], T, Z) - pts[:, 1]))) if len(pts) else None
        s = run.summary
        return out["martin_moyce_1952"], {"mean |Z - Z_KO|": out["koshizuka_oka_1996"],
                                          "Z at end": float(Z[-1]),
                                          "max density error": s["max_density_error"]}

    def label(self, dx):
        return f"dx = {dx:.4g}"


class Tank(Problem):
    key, title = "tank", "Hydrostatic tank (cases/hydrostatic_2d.yaml)"
    error_name = "rms (p - p_exact) / (rho0 g H)"
    reference = ("p_exact = rho0 g (H - y), H = 0.5 m the fill height (mass is conserved), over the "
                 "fluid particles deeper than one support radius (full neighbourhood); rms over "
                 "particles, relative to the bottom pressure rho0 g H")

    def resolutions(self):
        return [0.5 / 10, 0.5 / 15, 0.5 / 20] if self.args.quick else [0.5 / 20, 0.5 / 30, 0.5 / 40]

    def settle(self):
        return 1.0 if self.args.quick else 2.0

    def methods(self):
        return liquid_methods(True)

    def case_and_sets(self, dx, tmp):
        return os.path.join(CASES, "hydrostatic_2d.yaml"), [
            f"resolution.dx={dx!r}", f"time.end={self.settle()}", "output.interval=0"]

    def h(self, dx):
        return dx

    def metrics(self, run, dx):
        d = sphrun.read_group(run.snapshots()[-1])
        y, p, rho = d["position"][:, 1], d["pressure"], d["density"]
        H = 0.5
        H_support = run.summary["resolved"]["support"]
        full = y < H - H_support
        pe = 1000.0 * G * (H - y[full])
        err = float(np.sqrt(np.mean((p[full] - pe) ** 2)) / (1000.0 * G * H))
        bottom = y < 2 * dx
        pb = float(np.mean(p[bottom]) / (1000.0 * G * (H - np.mean(y[bottom]))) - 1) if bottom.any() else None
        return err, {"bottom pressure error": pb,
                     "max |rho - rho0| / rho0 (full)": float(np.abs(rho[full] / 1000.0 - 1).max()),
                     "top y": float(y.max())}

    def label(self, dx):
        return f"dx = {dx:.4g}"


class TaylorGreen(Problem):
    key, title = "tgv", "2D Taylor-Green vortex, periodic box (written by scripts/sphrun.py)"
    error_name = "|A / A_exact - 1|"
    reference = ("A = least-squares amplitude of the mode sin(kx) cos(ky), -cos(kx) sin(ky) in the "
                 "velocity field at t = 0.25 s; A_exact = U exp(-8 pi^2 nu t / L^2), U = 1 m/s, "
                 "L = 1 m, nu = 0.01 m^2/s (Re = 100); no initial pressure field (the case schema "
                 "sets one velocity per block, no pressure field: one block per particle), "
                 "WCSPH without its negative-pressure clamp")
    NU, END = 0.01, 0.25

    def resolutions(self):
        return [16, 24, 32] if self.args.quick else [32, 48, 64]

    def case_and_sets(self, n, tmp):
        path = os.path.join(tmp, f"taylor_green_{n}.yaml")
        if not os.path.exists(path):
            sphrun.taylor_green_case(path, n, nu=self.NU, end=self.END)
        return path, []

    def extra_sets(self, method):
        # The paper reading's default close-packed lattice puts no particle in a one-site block.
        return NO_CLAMP.get(method, []) + (["resolution.lattice=cubic"] if method == "hybrid paper" else [])

    def h(self, n):
        return 1.0 / n

    def metrics(self, run, n):
        d = sphrun.read_group(run.snapshots()[-1])
        a = sphrun.taylor_green_amplitude(d)
        exact = math.exp(-8 * math.pi ** 2 * self.NU * d["time"])
        return abs(a / exact - 1), {"A": a, "A_exact": exact, "max density error": run.summary["max_density_error"]}

    def label(self, n):
        return f"{n} x {n}"


class Poiseuille(Problem):
    key, title = "poiseuille", "Poiseuille start-up (cases/atlas/poiseuille.yaml)"
    error_name = "rms (u - u_series) / u_max"
    reference = ("series solution (Morris, Fox & Zhu 1997; data/reference/README.md, sign for "
                 "a force along +x) at t = 10 s, rms over the fluid particles, relative to the "
                 "steady peak u_max = F d^2 / (8 nu) = 0.1 m/s")
    F, NU, D = 0.008, 0.01, 1.0

    def resolutions(self):
        return [1 / 10, 1 / 15, 1 / 20] if self.args.quick else [1 / 20, 1 / 30, 1 / 40]

    def case_and_sets(self, dx, tmp):
        return os.path.join(CASES, "atlas", "poiseuille.yaml"), [f"resolution.dx={dx!r}"]

    def extra_sets(self, method):
        return NO_CLAMP.get(method, [])

    def h(self, dx):
        return dx

    def metrics(self, run, dx):
        d = sphrun.read_group(run.snapshots()[-1])
        y, u = d["position"][:, 1], d["velocity"][:, 0]
        ue = sphrun.poiseuille(y, d["time"], self.F, self.NU, self.D)
        umax = self.F * self.D ** 2 / (8 * self.NU)
        mid = np.abs(y - 0.5) < 0.75 * dx
        return float(np.sqrt(np.mean((u - ue) ** 2)) / umax), {
            "u(centre) / u_series(centre)": float(np.mean(u[mid]) / np.mean(ue[mid])) if mid.any() else None}

    def label(self, dx):
        return f"dx = {dx:.4g}"


class DamBreak3D(DamBreak2D):
    key, title = "dam3d", "3D dam break (cases/dam_break_3d.yaml)"
    error_name = "mean |Z - Z_MM|"
    reference = ("Martin & Moyce (1952) with a = 0.6 m (the column is 0.6 wide and 1.2 high, "
                 "n^2 = 2), front = largest x of fluid below y = 0.03 m, every 0.05 s to t = 0.3 s; "
                 "max density error from summary.json")

    def resolutions(self):
        return [0.6 / 9, 0.6 / 13, 0.6 / 18]

    def methods(self):
        return liquid_methods(False)

    def case_and_sets(self, dx, tmp):
        return os.path.join(CASES, "dam_break_3d.yaml"), [
            f"resolution.dx={dx!r}", "time.end=0.3", "output.interval=0.05"]

    def metrics(self, run, dx):
        return DamBreak2D.metrics(self, run, dx, width=0.6, low=0.03)

    def label(self, dx):
        return f"dx = 0.6/{round(0.6 / dx)}"


PROBLEMS = [Sod, DamBreak2D, Tank, TaylorGreen, Poiseuille, DamBreak3D]


# --- running -----------------------------------------------------------------------------------

def effect_costs(rec, summary):
    """Seconds per fluid particle-step of each effect's phase (summary.json timers, max over
    ranks, times the ranks: CPU seconds per particle-step)."""
    n = summary["particles"]["fluid"] * max(summary["steps"], 1)
    total = sum(t["mean"] for t in summary["timers"].values()) or 1.0
    out, share = {}, {}
    for name, t in summary["timers"].items():
        if name.startswith("viscosity") or name == "gravity":
            out[name] = t["mean"] * summary["ranks"] / n
            share[name] = t["mean"] / total
    rec["effects"], rec["effect_share"] = out, share


def run_problem(P, args, tmp, log):
    rows = []
    for method, sets in P.methods().items():
        for res in P.resolutions():
            case, extra = P.case_and_sets(res, tmp)
            allsets = list(sets) + extra + (P.extra_sets(base_name(method)) if hasattr(P, "extra_sets") else [])
            r = sphrun.run(case, allsets, ranks=args.ranks, tmp=tmp)
            rec = {"method": method, "res": res, "label": P.label(res), "h": P.h(res), "rc": r.rc,
                   "cpu": r.cpu, "wall_total": r.wall}
            s = r.summary
            if s:
                n = s["particles"]["fluid"] + s["particles"]["wall"]
                rec.update(status=s["status"], wall=s["wall_seconds"], particles=s["particles"]["fluid"],
                           walls=s["particles"]["wall"], steps=s["steps"],
                           mean_dt=s["time"] / max(s["steps"], 1), core_s_ranks=s["wall_seconds"] * s["ranks"],
                           counters=s.get("counters", {}), n=n)
                effect_costs(rec, s)
            if r.ok:
                try:
                    err, extra_m = P.metrics(r, res)
                    rec.update(error=err, extra=extra_m)
                except Exception as e:  # a run whose output the metric cannot read
                    rec.update(error=None, note=f"metric failed: {e}")
            else:
                why = (s or {}).get("status") or f"exit {r.rc}"
                rec.update(error=None, note=f"{why}: {r.err[:140]}")
            sphrun.cleanup(r)
            rows.append(rec)
            log(f"  {P.key:10s} {method:20s} {P.label(res):22s} rc {r.rc} "
                f"err {rec.get('error')!s:.10} cpu {r.cpu:.1f} s wall {r.wall:.1f} s")
    return rows


# --- writing -----------------------------------------------------------------------------------

def fmt(v, spec=".3g"):
    if v is None:
        return "—"
    if isinstance(v, float):
        return format(v, spec)
    return str(v)


def plot(P, rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.8))
    good = [r for r in rows if r.get("error") and r["error"] > 0]
    for method in dict.fromkeys(r["method"] for r in rows):
        pts = sorted((r["cpu"], r["error"]) for r in good if r["method"] == method)
        if pts:
            ax.loglog(*zip(*pts), "o-", label=method, ms=4)
    front = [good[i] for i in sphrun.pareto([(r["cpu"], r["error"]) for r in good])]
    if front:
        ax.loglog([r["cpu"] for r in front], [r["error"] for r in front], "k--", lw=1, zorder=0)
        ax.scatter([r["cpu"] for r in front], [r["error"] for r in front], s=120, facecolors="none",
                   edgecolors="k", label="Pareto front", zorder=5)
    if P.key == "sod":
        ks = [k for k in P.anchor]
        ax.axhline(P.anchor[1], color="grey", lw=0.5)
        ax.text(ax.get_xlim()[0], P.anchor[1], " anchor k = 1", va="bottom", fontsize=7, color="grey")
        ax.axhline(P.anchor[max(ks)], color="grey", lw=0.5)
        ax.text(ax.get_xlim()[0], P.anchor[max(ks)], f" anchor k = {max(ks)}", va="bottom", fontsize=7, color="grey")
    ax.set_xlabel("core-seconds (CPU s of the run's process tree)")
    ax.set_ylabel(P.error_name)
    ax.set_title(P.title, fontsize=9)
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return front


def write_doc(results, args, elapsed, path):
    mode = "--quick" if args.quick else "full"
    L = ["# The atlas: what accuracy costs, per method", "",
         f"Made by `scripts/atlas.py{' --quick' if args.quick else ''}` ({mode} mode, {args.ranks} rank(s) per run, "
         f"release build, this project's shared 2-core machine, {elapsed / 60:.1f} min of wall time in all; "
         f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}). Core-seconds are the CPU seconds "
         "(user + sys) of each run's process tree, set-up included; wall seconds are the run's own "
         "figure (summary.json) and carry the other sessions' load. Steps and mean dt (= t_end / steps) "
         "from summary.json. A run that fails or diverges is listed with its verdict, never dropped.", ""]
    if args.quick:
        L += ["Quick mode: coarse resolutions only, the hydrostatic tank settles 1 s (not the 2 s of the "
              "full mode), the dam break runs to t = 0.4 s (T = 1.77), the iterative solvers' error "
              "targets are swept on the tank and the dam break only; the 3D dam break is not run "
              "(full mode).", ""]
    closing = []
    for P, rows in results:
        L += [f"## {P.title}", "", f"Error: {P.error_name}; reference: {P.reference}.", ""]
        extra_keys = list(dict.fromkeys(k for r in rows for k in (r.get("extra") or {})))
        L += ["| method | resolution | particles (+ wall) | steps | mean dt [s] | wall [s] | core-s | "
              f"{P.error_name} | " + " | ".join(extra_keys) + " | note |",
              "| --- " * (9 + len(extra_keys)) + "| --- |"]
        for r in rows:
            ex = r.get("extra") or {}
            L.append(f"| {r['method']} | {r['label']} | {r.get('particles', '—')} (+{r.get('walls', 0)}) | "
                     f"{r.get('steps', '—')} | {fmt(r.get('mean_dt'))} | {fmt(r.get('wall'), '.2f')} | "
                     f"{r['cpu']:.2f} | {fmt(r.get('error'))} | "
                     + " | ".join(fmt(ex.get(k)) for k in extra_keys) + f" | {r.get('note', '')} |")
        L += ["", "Observed order p (error ~ h^p, least squares over the completed resolutions; h = dx, "
              "1/k for Sod, 1/n for Taylor-Green):", ""]
        L += ["| method | order p | errors, coarse to fine |", "| --- | --- | --- |"]
        for m in dict.fromkeys(r["method"] for r in rows):
            mr = [r for r in rows if r["method"] == m]
            p = sphrun.fit_order([r["h"] for r in mr if r.get("error")], [r["error"] for r in mr if r.get("error")])
            L.append(f"| {m} | {fmt(p, '.2f')} | {' / '.join(fmt(r.get('error')) for r in mr)} |")
        png = f"atlas_{P.key}.png"
        front = plot(P, rows, os.path.join(ROOT, "docs", png))
        L += ["", f"![{P.key}: error against core-seconds]({png})", ""]
        if front:
            best = min(front, key=lambda r: r["error"])
            cheap = min(front, key=lambda r: r["cpu"])
            line = (f"Pareto front: most accurate **{best['method']}** ({best['label']}, {P.error_name} "
                    f"{best['error']:.3g}, {best['cpu']:.1f} core-s); cheapest **{cheap['method']}** "
                    f"({cheap['label']}, {cheap['error']:.3g}, {cheap['cpu']:.1f} core-s); on the front: "
                    + ", ".join(f"{r['method']} {r['label']}" for r in front) + ".")
            L += [line, ""]
            closing.append(f"- {P.title.split(' (')[0]}: most accurate {best['method']} ({best['label']}), "
                           f"cheapest {cheap['method']} ({cheap['label']})")
        if P.key == "sod":
            L += ["The anchor (SWIFT/SPHENIX, adaptive h) for comparison: " +
                  ", ".join(f"k = {k}: {v:.3g}" for k, v in P.anchor.items()) + ".", ""]
    # Effects' cost per particle-step.
    L += ["## What each effect costs", "",
          "CPU seconds per fluid particle-step of each effect's phase (summary.json timers: the mean "
          "over ranks times the ranks, over fluid particles x steps), median over every run of the "
          "atlas that names the effect, with the phase's share of the run's timed sections. A case "
          "that does not name an effect builds no phase for it (tests/convergence/check_effects.py).", "",
          "| effect phase | runs | median [ns / particle-step] | min | max | median share of the step |",
          "| --- | --- | --- | --- | --- | --- |"]
    per = {}
    for _, rows in results:
        for r in rows:
            for k, v in (r.get("effects") or {}).items():
                per.setdefault(k, []).append((v, r.get("effect_share", {}).get(k)))
    for k, vs in sorted(per.items()):
        ns = [1e9 * v for v, _ in vs]
        sh = [s for _, s in vs if s is not None]
        L.append(f"| {k} | {len(ns)} | {np.median(ns):.0f} | {min(ns):.0f} | {max(ns):.0f} | "
                 f"{fmt(100 * float(np.median(sh)) if sh else None, '.1f')} % |")
    L += ["", "The timers are wall-clock sections of the stepping loop: on this shared machine the "
          "other sessions' load inflates some runs (hence the max column); the median is the figure "
          "to read.", ""]
    L += ["## Limits of this atlas", "",
          "- Taylor-Green: the case schema gives each fluid block one velocity and no pressure "
          "field, so the vortex starts from the analytic velocity (one block per particle) without "
          "its pressure p = -rho0 U^2 / 4 (cos 2kx + cos 2ky); the paper reading runs on the cubic "
          "lattice there (its default close-packed lattice puts no site in a one-site block). The "
          "vortex needs tension (p < 0 at the vortex centres without a background pressure): "
          "PCISPH and DFSPH clamp their pressures at p >= 0 (the free-surface rule, "
          "src/methods/pcisph/phases.hpp, src/methods/dfsph/phases.hpp) and the projection reading "
          "is a unilateral constraint (rho <= (1 + eta) rho0), so none of them can hold the vortex "
          "in this setup: their amplitudes turn negative (errors above 1). WCSPH runs without its "
          "negative-pressure clamp here (method.clamp_negative_pressure=false).",
          "- Hydrostatic tank: the tank starts from a uniform lattice at rest (no hydrostatic "
          "initial density), so the error after the settle includes the sloshing that is left; "
          "quick mode settles 1 s, full mode the issue's 2 s.",
          "- Sod: one support radius for every particle (no adaptive h in this code yet), H = 2.4 "
          "dx of the low-density side: the dense side is over-smoothed, unlike SWIFT's adaptive h; "
          "the liquid methods have no energy equation and are not run on it.",
          "- Dam break: the measured fronts of Martin & Moyce lag an inviscid computation (gate "
          "removal, wall friction; the SPH fronts lead them at fine resolution), and the front is "
          "the outermost particle centre (half a spacing behind the water's edge): the error "
          "against the experiment does not vanish with h, and its 'order' is no convergence "
          "order of the method.",
          "- The liquid methods are not run on Sod, the gas flavours not on the liquid problems.",
          "- The 3D dam break runs in full mode only.", ""]
    L += ["## Closing note", "", "Per problem, the method on the Pareto front at the highest accuracy "
          "and at the lowest cost (this run):", ""] + closing + [""]
    with open(path, "w") as f:
        f.write("\n".join(L) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--ranks", type=int, default=1)
    ap.add_argument("--only", default="", help="comma-separated problem keys")
    ap.add_argument("--no-write", action="store_true", help="do not write docs/atlas.md")
    ap.add_argument("--json", default="", help="also dump the raw rows to this file")
    ap.add_argument("--from-json", default="", help="rewrite the docs from the rows of an earlier --json dump")
    args = ap.parse_args()
    if args.from_json:
        import json
        with open(args.from_json) as f:
            dump = json.load(f)
        by_key = {cls.key: cls for cls in PROBLEMS}
        if isinstance(dump, list):  # the dump of an older version: rows only
            dump = {"elapsed": float("nan"), "rows": dump}
        results = [(by_key[k](args), rows) for k, rows in dump["rows"]]
        write_doc(results, args, dump["elapsed"], os.path.join(ROOT, "docs", "atlas.md"))
        return
    if not os.path.exists(sphrun.BINARY):
        sys.exit("no release build: cmake --preset release && cmake --build --preset release")
    sphrun.check_riemann()
    tmp = tempfile.mkdtemp(prefix="hybridsph_atlas_")
    t0 = time.monotonic()
    results = []
    keys = args.only.split(",") if args.only else None
    for cls in PROBLEMS:
        P = cls(args)
        if keys and P.key not in keys:
            continue
        if P.key == "dam3d" and args.quick:
            continue
        print(f"{P.key}: {P.title}", flush=True)
        rows = run_problem(P, args, tmp, lambda s: print(s, flush=True))
        results.append((P, rows))
    shutil.rmtree(tmp, ignore_errors=True)
    elapsed = time.monotonic() - t0
    if args.json:
        import json
        with open(args.json, "w") as f:
            json.dump({"elapsed": elapsed, "rows": [(P.key, rows) for P, rows in results]}, f, indent=1,
                      default=str)
    if not args.no_write:
        write_doc(results, args, elapsed, os.path.join(ROOT, "docs", "atlas.md"))
    print(f"done in {elapsed:.0f} s")


if __name__ == "__main__":
    main()
