#!/usr/bin/python3
"""Side-by-side benchmark of the 3D dam break (cases/dam_break_3d.yaml, issue 8).

    scripts/bench.py [END_TIME] [--methods wcsph,pcisph,dfsph,hybrid] [--ranks 1,2]
                                [--before-rev REV | --before BINARY] [--skins 0,0.1,0.2,0.3]
                                [--no-splishsplash] [--skin S] [--quick] [--write]
                                [--repeat N] [--ceiling] [--set KEY=VALUE ...]
    scripts/bench.py --flow [END_TIME] [--write]

The page's tables and plot are remade by one command (the lead's full run, ~1 h on a quiet
2-core machine):

    scripts/bench.py 0.02 --before-rev 0bcf3b7 --skins 0,0.1,0.2,0.3 --write

and a smoke run of every row in a few minutes (1 rank, t = 0.005 s; nothing written unless
--write is given) by

    scripts/bench.py --quick

Runs the case to END_TIME simulated seconds (default 0.02; --quick: 0.005 and 1 rank) with
each hybridsph method on 1 and 2 ranks (hybrid: method.reading=eos, the default liquid reading)
(1 rank pinned to core 0, 2 ranks to cores 0,1 with taskset), and, where the optional
pysplishsplash==2.19.0 installs into the script's own venv (build/bench-venv: benchmarks
only, never a build or test dependency), SPlisHSPlasH's WCSPH and DFSPH on the same scene
in the same invocation, single-threaded on core 0. --before-rev REV builds that git
revision (git archive into build/bench-before, release) and --before BINARY takes a ready
build: either adds a WCSPH 1-rank run of it for the per-phase table (before / after). --skins
adds WCSPH 1-rank runs at those Verlet skins (--skin, in units of the support radius; 0
rebuilds the lists every step) for the skin table. 2-rank runs set OpenMPI's
mpi_yield_when_idle (the cores are shared: a rank busy-polling for its peer would take the
time slice the peer needs).

--repeat N runs each method's rank counts N times, interleaved (1, 2, 1, 2, ...: a slow spell
of the shared host hits both counts alike), and takes the run with the minimum wall time of
each count for the tables and the strong-scaling figure (other sessions' load only adds time:
the minimum is the robust estimate of the run's own cost); a table of the repeats gives every
run's wall time, min / median, and the efficiency from the minima and from the medians. --set
KEY=VALUE (repeatable) is passed to every hybridsph run (e.g. --set method.density_error=0.001).
--ceiling adds, after each method's runs of each repeat, the same rank counts of
scripts/sync_ceiling.c (built with mpicc into build/sync_ceiling), a job of perfectly balanced
fixed work that synchronises as often as DFSPH does, on the same cores with the same MPI
settings: its 1 -> N efficiency is what the machine allows at that moment, and the table of the
ceiling gives it next to each method's, run for run (each repeat's 1-rank wall time over N times
its N-rank one; medians over the repeats).

Per solver: wall and CPU seconds per simulated second per core, fluid particle-steps per
second, steps and mean dt, average and max density error (compression (rho - rho0)/rho0,
clipped at 0, of the fluid, averaged over the particles and over the samples every 0.01 s;
max over the same samples), peak memory per particle (max RSS from /usr/bin/time, total and
net of the process's baseline: hybridsph --version, or python importing pysplishsplash; and
the summary's own figure, getrusage over all ranks, with the neighbour lists' and particle
arrays' share), and the hybridsph / SPlisHSPlasH ratios; the fastest liquid method is the
fastest hybridsph method whose average density error is at most 0.1 %. The load average
(uptime) before and after the runs is written with the tables. --write puts the tables, the plot
docs/bench_dam_break_3d.png and the per-phase tables into docs/benchmarks.md (replacing only
the section this script wrote before). The machine is shared: compare ratios of one run.

--flow runs only DFSPH, over the flow (END_TIME default 1.0 s: the surge, the impact on the far
wall and the run-up), where the 0.02 s window says little about a solver whose step grows and
shrinks with the flow: hybridsph (1 rank, core 1) and SPlisHSPlasH (core 0) started together, at
each code's default density target (1e-4 / maxError 0.01 %) and at a 0.1 % target (1e-3 /
0.1 %), then hybridsph alone at the 0.1 % target with SPlisHSPlasH's CFL number and at `time.cfl`
0.5, these two at once, one per core (FLOW_PAIRS):
steps, mean dt, density passes per step, CPU and wall seconds per simulated second, average and
max density error, fluid removed through the open top; --write puts the table into its own
section of docs/benchmarks.md. About 12 minutes on a quiet 2-core machine.
"""
import argparse
import glob
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from statistics import median

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BINARY = os.path.join(ROOT, "build", "release", "hybridsph")
CASE = os.path.join(ROOT, "cases", "dam_break_3d.yaml")
VENV = os.path.join(ROOT, "build", "bench-venv")
VPY = os.path.join(VENV, "bin", "python")
DOC = os.path.join(ROOT, "docs", "benchmarks.md")
PLOT = os.path.join(ROOT, "docs", "bench_dam_break_3d.png")
CEILING_SRC = os.path.join(ROOT, "scripts", "sync_ceiling.c")
CEILING = os.path.join(ROOT, "build", "sync_ceiling")
GLDISPATCH = "/usr/lib/x86_64-linux-gnu/libGLdispatch.so.0"
SAMPLE = 0.01  # density samples every SAMPLE simulated seconds (end / 4 for a shorter run)


def sample_interval(end):
    return min(SAMPLE, end / 4)
BEGIN, END = "<!-- bench.py: begin -->", "<!-- bench.py: end -->"

# The scene of cases/dam_break_3d.yaml (kept in step with it by hand).
DX = 0.6 / 27
TANK = (2.4, 2.0, 0.6)
COLUMN = (0.6, 1.2, 0.6)
RHO0 = 1000.0


# --------------------------------------------------------------------------------------------
# The venv (numpy, h5py, matplotlib; pysplishsplash optional)
# --------------------------------------------------------------------------------------------
def ensure_venv(splishsplash):
    if not os.path.exists(VPY):
        subprocess.run([sys.executable, "-m", "venv", VENV], check=True)
    def have(mod, preload=False):
        env = dict(os.environ)
        if preload:
            env["LD_PRELOAD"] = GLDISPATCH
        return subprocess.run([VPY, "-c", f"import {mod}"], env=env, capture_output=True).returncode == 0
    if not all(have(m) for m in ("numpy", "h5py", "matplotlib")):
        subprocess.run([VPY, "-m", "pip", "install", "-q", "numpy", "h5py", "matplotlib"], check=True)
    if not splishsplash:
        return False
    if not have("pysplishsplash", preload=True):
        r = subprocess.run([VPY, "-m", "pip", "install", "-q", "pysplishsplash==2.19.0"])
        if r.returncode != 0:
            print("pysplishsplash==2.19.0 did not install: SPlisHSPlasH rows left out", file=sys.stderr)
            return False
    return have("pysplishsplash", preload=True)


# --------------------------------------------------------------------------------------------
# SPlisHSPlasH worker (runs inside the venv, one process per solver)
# --------------------------------------------------------------------------------------------
# SPlisHSPlasH's Akinci et al. 2012 boundary is one layer of particles sampled on the tank's
# surface, each of volume 1 / sum_b' W(x_b - x_b') over its boundary neighbours. A fluid particle
# dx from that layer is not at rest: for a plane sampled like a lattice of spacing dx, the layer's
# contribution rho0 sum_b V_b W = rho0 S(dx) / S(0) (S(d): the kernel summed over a plane lattice
# at distance d) is 214 kg/m^3 where the missing fluid layer of hybridsph's lattice gives 150, so
# the first fluid layer starts 6.4 % compressed. The layer is at rest at the gap g where
# S(g) / S(0) = dx^3 S(dx): g = 1.10 dx for the cubic kernel with support 2 dx. The tank's surface is
# put there, 0.6 dx outside the fluid's edge (hybridsph's first wall layer is at dx / 2 outside it).
SPLISHSPLASH_WALL_GAP = 1.10  # [dx] from the first fluid layer to the boundary samples

# WCSPH with hybridsph's equation of state and step (docs/method.md, "WCSPH"; the case's
# time.cfl): Tait p = B((rho / rho0)^7 - 1), B = rho0 c0^2 / 7, c0 = 10 sqrt(2 g H), H the column's
# height; dt = cfl dx / c0 (hybridsph's summary: c0 48.52 m/s, dt 0.1145 ms). SPlisHSPlasH 2.19's
# default stiffness is B = 50 Pa (p in Pa: TimeStepWCSPH), i.e. no pressure to speak of: the
# column falls freely onto the floor (read back after 0.01 s: the ten densest particles, on the
# floor, still moving at -g t).
GRAVITY = 9.81
CFL = 0.25
C0 = 10.0 * (2.0 * GRAVITY * COLUMN[1]) ** 0.5
SPLISHSPLASH_WCSPH_STIFFNESS = RHO0 * C0 ** 2 / 7.0
SPLISHSPLASH_WCSPH_DT = CFL * DX / C0


def splishsplash_tank(out, gap):
    """An open-top box (no lid, as hybridsph's walls: sides x-, x+, y-, z-, z+) as an OBJ file,
    its faces `gap` dx outside the first fluid layer, i.e. (gap - 1/2) dx outside the tank of the
    case. The faces' normals point out of the box (the surface sampling does not read them)."""
    e = (gap - 0.5) * DX
    lo = [-e, -e, -e]
    hi = [TANK[0] + e, TANK[1] + e, TANK[2] + e]
    v = [(x, y, z) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    idx = lambda i, j, k: 1 + 4 * i + 2 * j + k  # 1-based vertex index of corner (i, j, k)
    quads = [  # each counter-clockwise seen from outside
        (idx(0, 0, 0), idx(0, 0, 1), idx(0, 1, 1), idx(0, 1, 0)),  # x-
        (idx(1, 0, 0), idx(1, 1, 0), idx(1, 1, 1), idx(1, 0, 1)),  # x+
        (idx(0, 0, 0), idx(1, 0, 0), idx(1, 0, 1), idx(0, 0, 1)),  # y- (floor)
        (idx(0, 0, 0), idx(0, 1, 0), idx(1, 1, 0), idx(1, 0, 0)),  # z-
        (idx(0, 0, 1), idx(1, 0, 1), idx(1, 1, 1), idx(0, 1, 1)),  # z+
    ]
    path = os.path.join(out, "tank.obj")
    with open(path, "w") as f:
        f.write("".join(f"v {x!r} {y!r} {z!r}\n" for x, y, z in v))
        for a, b, c, d in quads:
            f.write(f"f {a} {b} {c}\nf {a} {c} {d}\n")
    return path


def splishsplash_scene(method, end, out, gap=None):
    wc = method == "wcsph"
    gap = SPLISHSPLASH_WALL_GAP if gap is None else gap
    scene = {
        "Configuration": {
            "particleRadius": DX / 2,  # spacing 2 r = dx; cubic kernel, support 4 r = 2 dx
            "simulationMethod": 0 if wc else 4,  # 0 WCSPH, 4 DFSPH
            "gravitation": [0, -GRAVITY, 0],
            "cflMethod": 1,
            "cflFactor": 1,
            # WCSPH: SPlisHSPlasH's CFL step follows the fastest particle only, so its cap is the
            # step hybridsph's WCSPH takes (time.cfl dx / c0); DFSPH: SPlisHSPlasH's own default.
            "cflMaxTimeStepSize": SPLISHSPLASH_WCSPH_DT if wc else 0.005,
            # the first step's size (before any CFL estimate; SPlisHSPlasH's default 1 ms)
            **({"timeStepSize": SPLISHSPLASH_WCSPH_DT} if wc else {}),
            "boundaryHandlingMethod": 0,  # Akinci et al. 2012 boundary particles, as hybridsph
            "kernel": 0, "gradKernel": 0,  # cubic spline
            "stopAt": end,
            # 2.19 does not apply these to its WCSPH (read back after initSimulation(): 50, the
            # default), so the worker sets them again through the API (splishsplash_worker).
            **({"stiffness": SPLISHSPLASH_WCSPH_STIFFNESS, "exponent": 7} if wc else {}),
            "enablePartioExport": False, "enableVTKExport": False, "enableStateExport": False,
            "numberOfStepsPerRenderUpdate": 1,
        },
        "Materials": [{"id": "Fluid", "density0": RHO0, "viscosityMethod": 1, "viscosity": 0.01}],
        "RigidBodies": [{
            "geometryFile": splishsplash_tank(out, gap),  # in world coordinates: no transform
            "isDynamic": False, "isWall": True,
            "samplingMode": 1,  # regular triangle sampling (2.19's default; said explicitly)
        }],
        # SPlisHSPlasH fills a block with (end - start) / (2 r) - 1 particles per axis, from
        # start + 2 r: start and end one radius outside give 27 x 54 x 27 at (i + 1/2) dx, the
        # positions of hybridsph's fluid particles.
        "FluidBlocks": [{"denseMode": 0, "start": [-DX / 2] * 3,
                         "end": [c + DX / 2 for c in COLUMN]}],
    }
    path = os.path.join(out, f"splishsplash_{method}.json")
    with open(path, "w") as f:
        json.dump(scene, f, indent=1)
    return path


def splishsplash_worker(method, end, out, max_error=None):
    """Runs the scene as SimulatorBase.run() does (initSimulation(), runSimulation(), cleanup();
    WCSPH's stiffness and DFSPH's max_error (its maxError, in %, when given) set between the
    first two) with a per-step callback that times the loop (from the end of the first step to
    the end of the last, so set-up is excluded as in hybridsph's timers), samples the density
    and counts DFSPH's density passes."""
    import time
    import numpy as np
    import pysplishsplash as sph
    scene = splishsplash_scene(method, end, out)
    base = sph.Exec.SimulatorBase()
    base.init(sceneFile=scene, useGui=False, initialPause=False, stopAt=end, outputDir=out,
              useCache=False)
    base.setValueFloat(base.STOP_AT, end)
    sample = sample_interval(end)
    st = {"calls": 0, "samples": [], "next": sample, "sampling": 0.0, "passes": 0}

    def step():
        now = time.perf_counter()
        tm = sph.TimeManager.getCurrent()
        t = tm.getTime()
        if st["calls"] == 0:
            sim = sph.Simulation.getCurrent()
            fm = sim.getFluidModel(0)
            st.update(wall0=now, cpu0=time.process_time(), t0=t, fm=fm, n=fm.numActiveParticles(),
                      nb=sum(sim.getBoundaryModel(k).numberOfParticles()
                             for k in range(sim.numberOfBoundaryModels())))
        st["calls"] += 1
        st.update(wall1=now, cpu1=time.process_time(), t1=t)
        if method == "dfsph" and st["calls"] > 1:  # the passes of the step just timed
            st["passes"] += sph.Simulation.getCurrent().getTimeStep().getValueInt(
                sph.TimeStepDFSPH.SOLVER_ITERATIONS)
        if t >= st["next"] - 1e-9:
            fm = st["fm"]
            rho = np.frombuffer(fm.getFieldBuffer("density"), dtype=np.float32, count=st["n"])
            err = np.clip(rho / fm.getDensity0() - 1.0, 0.0, None)
            st["samples"].append((t, float(err.mean()), float(err.max())))
            st["next"] += sample
            st["sampling"] += time.perf_counter() - now

    base.setTimeStepCB(step)
    base.initSimulation()  # what SimulatorBase.run() does, with the stiffness set in between
    if method == "wcsph":
        ts = sph.Simulation.getCurrent().getTimeStep()
        ts.setValueFloat(sph.TimeStepWCSPH.STIFFNESS, SPLISHSPLASH_WCSPH_STIFFNESS)
        ts.setValueFloat(sph.TimeStepWCSPH.EXPONENT, 7.0)
    if method == "dfsph" and max_error is not None:
        ts = sph.Simulation.getCurrent().getTimeStep()
        ts.setValueFloat(sph.TimeStepDFSPH.MAX_ERROR, max_error)
        if abs(ts.getValueFloat(sph.TimeStepDFSPH.MAX_ERROR) - max_error) > 1e-6 * max_error:
            sys.exit(f"SPlisHSPlasH did not take maxError = {max_error} %")
    base.runSimulation()
    base.cleanup()
    json.dump({"solver": "SPlisHSPlasH " + ("WCSPH" if method == "wcsph" else "DFSPH"),
               "n_fluid": st["n"], "n_wall": st["nb"], "steps": st["calls"] - 1,
               "time": st["t1"] - st["t0"], "wall": st["wall1"] - st["wall0"] - st["sampling"],
               "cpu": st["cpu1"] - st["cpu0"], "samples": st["samples"],
               "passes": st["passes"] / max(1, st["calls"] - 1) if method == "dfsph" else None},
              open(os.path.join(out, "result.json"), "w"))


# --------------------------------------------------------------------------------------------
# Runs
# --------------------------------------------------------------------------------------------
def start_timed(cmd, out, env=None):
    """Starts cmd under /usr/bin/time; returns (the process, its time file). The time file sits
    next to `out`, not in it (hybridsph refuses an output folder holding other files)."""
    tfile = os.path.normpath(out) + ".time.txt"
    return subprocess.Popen(["/usr/bin/time", "-f", "%M %U %S", "-o", tfile] + cmd, env=env), tfile


def read_time(tfile):
    """(max RSS in bytes, user + sys seconds) from start_timed()'s time file."""
    rss_kb, user, sys_s = open(tfile).read().split()[-3:]
    return int(rss_kb) * 1024, float(user) + float(sys_s)


def timed(cmd, out, env=None):
    """Runs cmd under /usr/bin/time to its end (an error if it fails); returns read_time()."""
    proc, tfile = start_timed(cmd, out, env)
    if proc.wait() != 0:
        raise subprocess.CalledProcessError(proc.returncode, cmd)
    return read_time(tfile)


def hybridsph_densities(out):
    import h5py
    import numpy as np
    samples = []
    for f in sorted(glob.glob(os.path.join(out, "snapshot_*.h5"))):
        h = h5py.File(f, "r")
        t = float(h.attrs["time"]) if "time" in h.attrs else None
        rho = h["fluid/density"][:]
        err = np.clip(rho / RHO0 - 1.0, 0.0, None)
        samples.append((t, float(err.mean()), float(err.max())))
    return samples[1:]  # the initial snapshot is not a sample of the flow


def run_hybridsph(binary, method, ranks, end, skin, tmp, env, label=None, overrides=(), rep=0):
    import sphrun  # in the venv (its numpy), like the other imports of the runs
    out = os.path.join(tmp, f"{label or 'hybridsph'}_{method}_np{ranks}" + (f"_r{rep}" if rep else ""))
    os.makedirs(out, exist_ok=True)
    launch, env = sphrun.pinned_mpirun(ranks, env)
    cmd = launch + ["-np", str(ranks), binary, CASE,
           "--output", out, "--quiet", "--set", f"time.end={end}", "--set", f"method.type={method}",
           "--set", f"output.interval={sample_interval(end)}"]
    if method == "hybrid" and label != "before":
        cmd += ["--set", "method.reading=eos"]  # the liquid reading (the default, said explicitly)
    if skin is not None:
        cmd += ["--skin", str(skin)]
    for o in overrides:
        cmd += ["--set", o]
    rss, cpu = timed(cmd, out, env)
    s = json.load(open(os.path.join(out, "summary.json")))
    name = "hybrid (eos)" if method == "hybrid" and label != "before" else method
    return {"solver": f"hybridsph {name}" + (f" ({label})" if label else ""), "ranks": ranks,
            "n_fluid": s["particles"]["fluid"], "n_wall": s["particles"]["wall"],
            "steps": s["steps"], "time": s["time"], "wall": s["wall_seconds"], "cpu": cpu,
            "rss": rss, "samples": hybridsph_densities(out), "run_max": s["max_density_error"],
            "timers": s["timers"], "counters": s.get("counters", {}), "cmd": cmd,
            "memory": s.get("memory")}


def run_ceiling(ranks, env):
    """The synthetic job of scripts/sync_ceiling.c on `ranks` ranks, launched as run_hybridsph()
    launches the solver; its JSON line (wall: the slowest rank's seconds over the passes)."""
    import sphrun
    launch, env = sphrun.pinned_mpirun(ranks, env)
    cmd = launch + ["-np", str(ranks), sphrun.build_c(CEILING_SRC, CEILING)]
    out = subprocess.run(cmd, env=env, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def ceiling_table(runs, ceiling):
    """Per method: the 1 -> N efficiency of each repeat (1-rank wall over N times the N-rank
    wall of the same repeat) for hybridsph and for the synthetic job run right after it, and
    their medians; the last row pools the synthetic job's repeats over all methods."""
    rows = ["| run | ranks | efficiency of each repeat, in order | median | synthetic job (scripts/sync_ceiling.c) right after, each repeat | median | hybridsph / synthetic (medians) |",
            "| --- | --- | --- | --- | --- | --- | --- |"]
    pooled = {}
    for method, per_rank in runs.items():
        one = per_rank.get(1, [])
        for n, times in per_rank.items():
            if n == 1 or not one:
                continue
            hyb = [a / (n * b) for a, b in zip(one, times)]
            syn = [a["wall"] / (n * b["wall"]) for a, b in zip(ceiling[method][1], ceiling[method][n])]
            pooled.setdefault(n, []).extend(syn)
            rows.append(f"| hybridsph {method} | {n} | {', '.join(f'{100 * e:.0f} %' for e in hyb)} | "
                        f"{100 * median(hyb):.0f} % | {', '.join(f'{100 * e:.0f} %' for e in syn)} | "
                        f"{100 * median(syn):.0f} % | {median(hyb) / median(syn):.2f} |")
    for n, syn in pooled.items():
        rows.append(f"| synthetic job, all repeats | {n} | | | {', '.join(f'{100 * e:.0f} %' for e in syn)} | "
                    f"{100 * median(syn):.0f} % (min {100 * min(syn):.0f} %, max {100 * max(syn):.0f} %) | |")
    return "\n".join(rows)


def splishsplash_command(method, end, out, max_error=None):
    cmd = ["taskset", "-c", "0", VPY, os.path.abspath(__file__), "--worker", method, str(end), out]
    return cmd + ([str(max_error)] if max_error is not None else [])


def run_splishsplash(method, end, tmp):
    out = os.path.join(tmp, f"splishsplash_{method}")
    os.makedirs(out, exist_ok=True)
    env = dict(os.environ, LD_PRELOAD=GLDISPATCH, OMP_NUM_THREADS="1")
    cmd = splishsplash_command(method, end, out)
    rss, _ = timed(cmd, out, env)
    r = json.load(open(os.path.join(out, "result.json")))
    r.update(ranks=1, rss=rss, cmd=cmd)
    return r


def build_revision(rev):
    """The release binary of git revision `rev`, built from `git archive` in build/bench-before."""
    where = os.path.join(ROOT, "build", "bench-before", rev)
    binary = os.path.join(where, "build", "release", "hybridsph")
    if not os.path.exists(binary):
        os.makedirs(where, exist_ok=True)
        archive = subprocess.run(["git", "-C", ROOT, "archive", rev], check=True, capture_output=True)
        subprocess.run(["tar", "-x", "-C", where], input=archive.stdout, check=True)
        subprocess.run(["cmake", "--preset", "release"], cwd=where, check=True, stdout=subprocess.DEVNULL)
        subprocess.run(["cmake", "--build", "--preset", "release", "--target", "hybridsph"], cwd=where,
                       check=True, stdout=subprocess.DEVNULL)
    return binary


def skin_table(runs):
    rows = ["| skin [H] | steps | neighbour rebuilds | wall [s] | CPU [s] | candidate search [s] | "
            "pair selection [s] | phases [s] |", "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for skin, r in runs:
        t = r["timers"]
        get = lambda k: t.get(k, {}).get("max", 0.0)
        phases = sum(v["max"] for k, v in t.items()
                     if k not in ("migrate", "halo", "neighbours", "neighbour-select", "halo-refresh",
                                  "integrate", "diagnostics", "output"))
        rows.append(f"| {skin} | {r['steps']} | {r['counters'].get('neighbour_rebuild', {}).get('total', 0):.0f} | "
                    f"{r['wall']:.1f} | {r['cpu']:.1f} | {get('neighbours'):.2f} | "
                    f"{get('neighbour-select'):.2f} | {phases:.2f} |")
    return "\n".join(rows)


def baseline_rss(env):
    tmp = tempfile.mkdtemp(prefix="hybridsph_bench_rss_")
    hyb, _ = timed([BINARY, "--version"], tmp, env)
    return hyb


def splishsplash_baseline_rss():
    tmp = tempfile.mkdtemp(prefix="hybridsph_bench_rss_")
    env = dict(os.environ, LD_PRELOAD=GLDISPATCH)
    rss, _ = timed([VPY, "-c", "import numpy, pysplishsplash"], tmp, env)
    return rss


# --------------------------------------------------------------------------------------------
# Tables
# --------------------------------------------------------------------------------------------
def figures(r, base_rss):
    T = r["time"]
    cores = r["ranks"]
    avg = sum(s[1] for s in r["samples"]) / max(1, len(r["samples"]))
    mx = max((s[2] for s in r["samples"]), default=0.0)
    n = r["n_fluid"] + r["n_wall"]
    return {
        "wall_per_sim": r["wall"] * cores / T,
        "cpu_per_sim": r["cpu"] / T,
        "pss": r["n_fluid"] * r["steps"] / r["wall"],
        "pss_core": r["n_fluid"] * r["steps"] / r["wall"] / cores,
        "dt": T / r["steps"],
        "avg_err": avg,
        "max_err": mx,
        "mem": r["rss"] / n if r["ranks"] == 1 else None,
        "mem_net": (r["rss"] - base_rss) / n if r["ranks"] == 1 else None,
    }


def solver_table(results):
    rows = ["| solver | ranks (cores) | fluid | wall | steps | mean dt [ms] | wall [s] | "
            "wall s / sim s / core | CPU s / sim s | fluid particle-steps/s (per core) | "
            "avg density error | max density error | peak memory / particle [B] (net) |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in results:
        f = r["fig"]
        mem = f"{f['mem']:.0f} ({f['mem_net']:.0f})" if f["mem"] is not None else "—"
        rows.append(
            f"| {r['solver']} | {r['ranks']} | {r['n_fluid']} | {r['n_wall']} | {r['steps']} | "
            f"{1000 * f['dt']:.3f} | {r['wall']:.1f} | {f['wall_per_sim']:.0f} | "
            f"{f['cpu_per_sim']:.0f} | {f['pss']:.3g} ({f['pss_core']:.3g}) | "
            f"{100 * f['avg_err']:.3f} % | {100 * f['max_err']:.2f} % | {mem} |")
    return "\n".join(rows)


def memory_table(results):
    """The summary's own memory figure (hybridsph 1-rank runs): getrusage's peak resident set
    and the busiest rank's neighbour lists and particle arrays at their largest."""
    rows = ["| solver | peak RSS (summary) [MB] | per particle [B] | neighbour lists [MB] | "
            "particle arrays [MB] | lists per fluid particle [B] |",
            "| --- | --- | --- | --- | --- | --- |"]
    for r in results:
        m = r.get("memory")
        if not m or r["ranks"] != 1:
            continue
        rows.append(f"| {r['solver']} | {m['peak_rss_bytes_total'] / 1e6:.1f} | "
                    f"{m['peak_rss_bytes_per_particle']:.0f} | "
                    f"{m['neighbour_list_bytes_max_rank'] / 1e6:.1f} | "
                    f"{m['particle_array_bytes_max_rank'] / 1e6:.1f} | "
                    f"{m['neighbour_list_bytes_max_rank'] / r['n_fluid']:.0f} |")
    return "\n".join(rows)


def ratio_table(results):
    def find(name, ranks=1):
        return next((r for r in results if r["solver"] == name and r["ranks"] == ranks), None)
    sw, sd = find("SPlisHSPlasH WCSPH"), find("SPlisHSPlasH DFSPH")
    hw = find("hybridsph wcsph")
    liquid = [r for r in results if r["solver"] in ("hybridsph pcisph", "hybridsph hybrid (eos)",
                                                    "hybridsph dfsph", "hybridsph wcsph")
              and r["ranks"] == 1]
    accurate = [r for r in liquid if r["fig"]["avg_err"] <= 0.001]
    rows = ["| figure | hybridsph | SPlisHSPlasH | ratio (hybridsph / SPlisHSPlasH) | target |",
            "| --- | --- | --- | --- | --- |"]
    if hw and sw:
        a, b = hw["fig"]["pss_core"], sw["fig"]["pss_core"]
        rows.append(f"| WCSPH fluid particle-steps/s per core | {a:.3g} | {b:.3g} | {a / b:.2f} | >= 2 |")
        a, b = hw["fig"]["cpu_per_sim"], sw["fig"]["cpu_per_sim"]
        rows.append(f"| WCSPH CPU s per sim s | {a:.0f} | {b:.0f} | {a / b:.2f} | |")
    if accurate:
        best = min(accurate, key=lambda r: r["fig"]["wall_per_sim"])
        a = best["fig"]["wall_per_sim"]
        b = sd["fig"]["wall_per_sim"] if sd else None
        rows.append(f"| fastest liquid method at avg density error <= 0.1 % ({best['solver']}) "
                    f"wall s / sim s / core vs DFSPH | {a:.0f} | " + (f"{b:.0f} | {a / b:.2f}" if b else "| ")
                    + f" | <= 0.5 (here {100 * best['fig']['avg_err']:.3f} %"
                    + (f" vs {100 * sd['fig']['avg_err']:.3f} %" if sd else "") + ") |")
    for r in liquid:
        if sd and r is not (min(accurate, key=lambda q: q["fig"]["wall_per_sim"]) if accurate else None):
            a, b = r["fig"]["wall_per_sim"], sd["fig"]["wall_per_sim"]
            rows.append(f"| {r['solver']} wall s / sim s / core vs DFSPH (avg density error "
                        f"{100 * r['fig']['avg_err']:.3f} %) | {a:.0f} | {b:.0f} | {a / b:.2f} | |")
    one = {r["solver"]: r for r in results if r["ranks"] == 1}
    for r in results:
        if r["ranks"] == 2 and r["solver"] in one:
            eff = one[r["solver"]]["wall"] / (2 * r["wall"])  # the fastest runs (--repeat)
            spread = ""
            if len(r.get("repeats", [])) > 1:
                med = median(one[r["solver"]]["repeats"]) / (2 * median(r["repeats"]))
                spread = f" (fastest of {len(r['repeats'])} each; medians: {100 * med:.0f} %)"
            rows.append(f"| strong scaling 1 -> 2 ranks, {r['solver']} | {100 * eff:.0f} %{spread} | | | >= 90 % |")
            c = r["counters"]
            if "rank_pairs_max" in c and c.get("pairs", {}).get("total"):
                # Load-independent: the pairs of the busiest rank against an even share, summed
                # over the steps (every phase loops over them); what a machine with equal, quiet
                # cores and free communication would give at most.
                bound = c["pairs"]["total"] / (r["ranks"] * c["rank_pairs_max"]["total"])
                rows.append(f"| balance bound 1 -> 2 ranks, {r['solver']} (pairs of all ranks / "
                            f"({r['ranks']} x the busiest rank's), over the steps) | {100 * bound:.1f} % | | | |")
    ref = sd or sw  # memory against SPlisHSPlasH's DFSPH (its liquid solver), else its WCSPH
    for r in results:
        if r["fig"]["mem"] is not None and r["solver"].startswith("hybridsph"):
            rows.append(f"| peak memory per particle, {r['solver']} (net of baseline) | "
                        f"{r['fig']['mem']:.0f} B ({r['fig']['mem_net']:.0f} B) | "
                        + (f"{ref['fig']['mem']:.0f} B ({ref['fig']['mem_net']:.0f} B), {ref['solver']}"
                           f" | {r['fig']['mem'] / ref['fig']['mem']:.2f}" if ref else " | ")
                        + " | <= 400 B at >= 1e5 particles |")
    return "\n".join(rows)


def repeat_table(results):
    """Every run of --repeat: wall seconds in the order run, min / median, and the 1 -> N rank
    efficiency from the minima and from the medians."""
    rows = ["| solver | ranks | wall [s] of each run, in order | min [s] | median [s] | min / median | "
            "efficiency from the minima | from the medians |",
            "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    one = {r["solver"]: r for r in results if r["ranks"] == 1 and "repeats" in r}
    for r in results:
        if "repeats" not in r:
            continue
        w = r["repeats"]
        eff = eff_med = ""
        base = one.get(r["solver"])
        if base and r["ranks"] > 1:
            eff = f"{100 * min(base['repeats']) / (r['ranks'] * min(w)):.0f} %"
            eff_med = f"{100 * median(base['repeats']) / (r['ranks'] * median(w)):.0f} %"
        rows.append(f"| {r['solver']} | {r['ranks']} | {', '.join(f'{x:.2f}' for x in w)} | {min(w):.2f} | "
                    f"{median(w):.2f} | {min(w) / median(w):.3f} | {eff} | {eff_med} |")
    return "\n".join(rows)


def phase_table(r):
    t = r["timers"]
    total = sum(v["max"] for v in t.values())
    rows = [f"{r['solver']}, {r['ranks']} rank(s), {r['steps']} steps, wall {r['wall']:.1f} s"
            + (f", neighbour rebuilds {r['counters']['neighbour_rebuild']['total']:.0f}"
               if "neighbour_rebuild" in r["counters"] else "") + ":", "",
            "| section | max over ranks [s] | share |", "| --- | --- | --- |"]
    for k, v in t.items():
        rows.append(f"| {k} | {v['max']:.3f} | {100 * v['max'] / total:.1f} % |")
    return "\n".join(rows)


def plot(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for r in results:
        f = r["fig"]
        marker = "s" if r["solver"].startswith("SPlisHSPlasH") else "o"
        ax.scatter(f["wall_per_sim"], 100 * max(f["avg_err"], 1e-6), marker=marker)
        ax.annotate(f"{r['solver']} np{r['ranks']}", (f["wall_per_sim"], 100 * max(f["avg_err"], 1e-6)),
                    fontsize=7, xytext=(4, 3), textcoords="offset points")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall seconds per simulated second per core")
    ax.set_ylabel("average density error [%]")
    ax.set_title("3D dam break (39,366 fluid particles)")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


# --------------------------------------------------------------------------------------------
# DFSPH over the flow (--flow): both codes at once, each on its own core
# --------------------------------------------------------------------------------------------
# (what is compared, hybridsph's --set overrides, SPlisHSPlasH's maxError in % or None: no
# SPlisHSPlasH run). maxError is SPlisHSPlasH's target for its average density error, as
# hybridsph's method.density_error (a fraction); its divergence target stays at 0.1 % in both.
FLOW_PAIRS = [
    ("each code's default target: hybridsph `method.density_error` 1e-4, SPlisHSPlasH "
     "`maxError` 0.01 %", [], 0.01),
    ("a 0.1 % target: hybridsph `method.density_error` 1e-3, SPlisHSPlasH `maxError` 0.1 %",
     ["method.density_error=0.001"], 0.1),
    ("a 0.1 % target, hybridsph at SPlisHSPlasH's CFL number (`time.cfl` 0.4: dt <= 0.4 dx / "
     "v, SPlisHSPlasH's cflFactor 1 x 0.4 x diameter / v)",
     ["method.density_error=0.001", "time.cfl=0.4"], None),
    ("a 0.1 % target, hybridsph at `time.cfl` 0.5 (the fastest measured at <= 0.1 %: 853-889 "
     "steps in four rounding variants against 950-993 at 0.4, docs/method.md, \"A step late\")",
     ["method.density_error=0.001", "time.cfl=0.5"], None),
]
FLOW_BEGIN, FLOW_END = "<!-- bench.py --flow: begin -->", "<!-- bench.py --flow: end -->"


def flow_row(code, label, r):
    T = r["time"]
    avg = sum(x[1] for x in r["samples"]) / max(1, len(r["samples"]))
    mx = max((x[2] for x in r["samples"]), default=0.0)
    return {"code": code, "label": label, "T": T, "steps": r["steps"], "dt": T / max(1, r["steps"]),
            "passes": r.get("passes"), "cpu_per_sim": r["cpu"] / T, "wall_per_sim": r["wall"] / T,
            "avg": avg, "max": mx, "removed": r.get("removed"), "rc": r.get("rc", 0)}


def run_flow(end, tmp, env):
    """Each FLOW_PAIRS entry with a SPlisHSPlasH target: hybridsph DFSPH on core 1 (1 rank, no
    mpirun) and SPlisHSPlasH's DFSPH on core 0, started together. The entries without one run
    two at a time, hybridsph on both cores, so that every run carries a busy neighbour core (a
    core alone ran up to 30 % faster: docs/benchmarks.md, "what this machine lets a 2-rank run
    show"). Returns one row per run."""
    rows = []
    sph_env = dict(env, LD_PRELOAD=GLDISPATCH)

    def hybridsph_run(k, core):
        label, overrides, _ = FLOW_PAIRS[k]
        hout = os.path.join(tmp, f"flow{k}_hybridsph")
        os.makedirs(hout)
        hcmd = ["taskset", "-c", str(core), BINARY, CASE, "--output", hout, "--quiet", "--set",
                "method.type=dfsph", "--set", f"time.end={end}", "--set",
                f"output.interval={sample_interval(end)}"]
        for o in overrides:
            hcmd += ["--set", o]
        print(f"DFSPH over the flow to t = {end} s: {label} ...", flush=True)
        return ("hybridsph", k, hout) + start_timed(hcmd, hout, env)

    # Batches: an entry with its SPlisHSPlasH run, or up to two hybridsph-only entries.
    batches, alone = [], []
    for k, (_, _, max_error) in enumerate(FLOW_PAIRS):
        if max_error is None:
            alone.append(k)
            if len(alone) == 2:
                batches.append(alone)
                alone = []
        else:
            batches.append([k])
    if alone:
        batches.append(alone)
    for batch in batches:
        procs = []
        for n, k in enumerate(batch):
            procs.append(hybridsph_run(k, 1 if n == 0 else 0))
            max_error = FLOW_PAIRS[k][2]
            if max_error is not None:
                sout = os.path.join(tmp, f"flow{k}_splishsplash")
                os.makedirs(sout)
                procs.append(("SPlisHSPlasH", k, sout) + start_timed(
                    splishsplash_command("dfsph", end, sout, max_error), sout, sph_env))
        for code, k, out, proc, tfile in procs:
            rc = proc.wait()
            _, cpu = read_time(tfile)
            if code == "hybridsph":
                s = json.load(open(os.path.join(out, "summary.json")))
                c = s.get("counters", {}).get("dfsph_density_iterations", {})
                r = {"time": s["time"], "steps": s["steps"], "cpu": cpu, "wall": s["wall_seconds"],
                     "samples": hybridsph_densities(out), "passes": c.get("mean"), "rc": rc,
                     "removed": (s.get("removed") or {}).get("fluid", 0)}
            else:
                if rc != 0:
                    print(f"SPlisHSPlasH failed (exit {rc})", file=sys.stderr)
                    continue
                r = json.load(open(os.path.join(out, "result.json")))
            rows.append(flow_row(code, FLOW_PAIRS[k][0], r))
    return rows


def flow_table(rows):
    out = ["| code | configuration | t reached [s] | steps | mean dt [ms] | density passes per step "
           "(mean) | CPU s / sim s | wall s / sim s | avg density error | max density error | "
           "fluid removed |", "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        reached = f"{r['T']:.4g}" + ("" if r["rc"] == 0 else f" (exit {r['rc']})")
        passes = "-" if r["passes"] is None else f"{r['passes']:.2f}"
        removed = "-" if r["removed"] is None else str(r["removed"])
        out.append(f"| {r['code']} | {r['label']} | {reached} | {r['steps']} | {1e3 * r['dt']:.3g} | "
                   f"{passes} | {r['cpu_per_sim']:.0f} | {r['wall_per_sim']:.0f} | "
                   f"{100 * r['avg']:.4f} % | {100 * r['max']:.2f} % | {removed} |")
    return "\n".join(out)


def write_flow(args, rows, load_before, load_after):
    def find(code, k):
        return next((r for r in rows if r["code"] == code and r["label"] == FLOW_PAIRS[k][0]), None)
    text = ["### DFSPH over the flow, side by side (scripts/bench.py --flow)", "",
            f"`scripts/bench.py {' '.join(sys.argv[1:])}` — cases/dam_break_3d.yaml with DFSPH to "
            f"t = {args.end} s (or as far as the run got), release build; hybridsph on 1 rank pinned "
            "to core 1 (no mpirun), SPlisHSPlasH 2.19 (bench.py's scene, 1 thread) on core 0, each "
            "pair started together, so that both carry the same machine load; the rows without "
            "SPlisHSPlasH two at once, the second on core 0. CPU s: hybridsph the "
            "process's user + sys (set-up and a snapshot every "
            f"{sample_interval(args.end):g} s included), SPlisHSPlasH its stepping loop's process "
            "time; wall s: each code's own loop. Density error as in the table above, sampled "
            f"every {sample_interval(args.end):g} s. Machine load (1/5/15 min): "
            f"{load_before[0]:.1f} / {load_before[1]:.1f} / {load_before[2]:.1f} before, "
            f"{load_after[0]:.1f} / {load_after[1]:.1f} / {load_after[2]:.1f} after.", "",
            flow_table(rows), ""]
    lines = []
    for k, (label, _, max_error) in enumerate(FLOW_PAIRS):
        h, sp = find("hybridsph", k), find("SPlisHSPlasH", k)
        if h and sp:
            lines.append(f"- {label}: hybridsph / SPlisHSPlasH CPU per simulated second "
                         f"**{h['cpu_per_sim'] / sp['cpu_per_sim']:.2f}** (target <= 0.5).")
    base = find("SPlisHSPlasH", 0)
    ok = [r for r in rows if r["code"] == "hybridsph" and r["avg"] <= 1e-3 and r["rc"] == 0]
    if base and ok:
        best = min(ok, key=lambda r: r["cpu_per_sim"])
        lines.append(f"- The fastest hybridsph configuration at <= 0.1 % average density error "
                     f"({best['label']}; {100 * best['avg']:.3f} %) against SPlisHSPlasH at its "
                     f"default target ({100 * base['avg']:.3f} %): "
                     f"**{best['cpu_per_sim'] / base['cpu_per_sim']:.2f}** (target <= 0.5); "
                     f"{best['cpu_per_sim']:.0f} CPU s per simulated second against the issue's "
                     "absolute 72 s.")
    text += lines
    text = "\n".join(text)
    print(text)
    if args.write:
        write_doc(text, FLOW_BEGIN, FLOW_END)
        print(f"wrote {DOC}")


def write_doc(text, begin=BEGIN, end=END):
    doc = open(DOC).read() if os.path.exists(DOC) else ""
    block = f"{begin}\n{text.strip()}\n{end}\n"
    if begin in doc and end in doc:
        doc = doc[:doc.index(begin)] + block + doc[doc.index(end) + len(end) + 1:]
    else:
        doc = doc.rstrip("\n") + "\n\n" + block
    open(DOC, "w").write(doc)


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--worker":
        splishsplash_worker(sys.argv[2], float(sys.argv[3]), sys.argv[4],
                            float(sys.argv[5]) if len(sys.argv) > 5 else None)
        return
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("end", type=float, nargs="?", help="simulated end time [s] (default 0.02, "
                    "--quick 0.005)")
    ap.add_argument("--methods", default="wcsph,pcisph,dfsph,hybrid",
                    help="hybridsph methods (hybrid runs its liquid reading, eos)")
    ap.add_argument("--ranks", help="rank counts (default 1,2; --quick 1)")
    ap.add_argument("--quick", action="store_true",
                    help="a smoke run of every row: t = 0.005 s, 1 rank (unless given)")
    ap.add_argument("--before", help="another hybridsph binary: WCSPH 1 rank, for the phase table")
    ap.add_argument("--before-rev", help="git revision to build and run as --before")
    ap.add_argument("--skins", help="WCSPH 1-rank runs at these Verlet skins [H], e.g. 0,0.1,0.2,0.3")
    ap.add_argument("--skin", type=float, help="--skin of this build's runs (default: its own)")
    ap.add_argument("--no-splishsplash", action="store_true")
    ap.add_argument("--write", action="store_true", help="update docs/benchmarks.md and the plot")
    ap.add_argument("--repeat", type=int, default=1,
                    help="runs of each hybridsph method and rank count, interleaved; the fastest counts")
    ap.add_argument("--ceiling", action="store_true",
                    help="after each method's runs of each repeat, the synthetic job of "
                         "scripts/sync_ceiling.c on the same rank counts: the machine's own ceiling")
    ap.add_argument("--set", action="append", default=[], dest="overrides", metavar="KEY=VALUE",
                    help="passed to every hybridsph run (repeatable)")
    ap.add_argument("--flow", action="store_true",
                    help="only DFSPH over the flow (END default 1.0): both codes at once, each on "
                         "its own core, at each code's default target and at 0.1 %%")
    args = ap.parse_args()
    if args.end is None:
        args.end = 1.0 if args.flow else 0.005 if args.quick else 0.02
    if args.ranks is None:
        args.ranks = "1" if args.quick else "1,2"
    if args.repeat < 1:
        sys.exit("--repeat must be at least 1")
    # In the venv or not: by its prefix (the venv's python is a symlink to the system's, so the
    # interpreters' real paths are the same file).
    if os.path.realpath(sys.prefix) != os.path.realpath(VENV):
        have_sph = ensure_venv(not args.no_splishsplash)
        os.execv(VPY, [VPY, os.path.abspath(__file__)] + sys.argv[1:]
                 + ([] if have_sph else ["--no-splishsplash"]))
    if not os.path.exists(BINARY):
        sys.exit("no release build: run scripts/build.sh first")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMP_NUM_THREADS="1")
    tmp = tempfile.mkdtemp(prefix="hybridsph_bench_")
    load_before = os.getloadavg()
    if args.flow:
        if args.no_splishsplash:
            sys.exit("--flow compares with SPlisHSPlasH: pysplishsplash did not install")
        rows = run_flow(args.end, tmp, env)
        write_flow(args, rows, load_before, os.getloadavg())
        shutil.rmtree(tmp, ignore_errors=True)
        return
    results = []
    rank_counts = list(dict.fromkeys(int(r) for r in args.ranks.split(",")))
    wall_times, ceiling = {}, {}  # per method and rank count: each repeat's wall s; the synthetic's
    for method in args.methods.split(","):
        runs = {n: [] for n in rank_counts}
        ceiling[method] = {n: [] for n in rank_counts}
        for rep in range(args.repeat):  # interleaved: 1, 2, 1, 2, ...
            for ranks in rank_counts:
                print(f"hybridsph {method} on {ranks} rank(s)"
                      + (f", run {rep + 1} of {args.repeat}" if args.repeat > 1 else "") + " ...", flush=True)
                runs[ranks].append(run_hybridsph(BINARY, method, ranks, args.end, args.skin, tmp, env,
                                                 overrides=args.overrides, rep=rep))
            for ranks in rank_counts if args.ceiling else ():
                print(f"synthetic job (scripts/sync_ceiling.c) on {ranks} rank(s) ...", flush=True)
                ceiling[method][ranks].append(run_ceiling(ranks, env))
        wall_times[method] = {n: [r["wall"] for r in runs[n]] for n in rank_counts}
        for ranks in rank_counts:  # the fastest run of each count stands for it
            best = min(runs[ranks], key=lambda r: r["wall"])
            best["repeats"] = wall_times[method][ranks]
            results.append(best)
    before = None
    if args.before_rev:
        print(f"building {args.before_rev} ...", flush=True)
        args.before = build_revision(args.before_rev)
    if args.before:
        print("hybridsph wcsph (before) on 1 rank ...", flush=True)
        before = run_hybridsph(args.before, "wcsph", 1, args.end, None, tmp, env, label="before",
                               overrides=args.overrides)
    skins = []
    for skin in (args.skins.split(",") if args.skins else []):
        print(f"hybridsph wcsph, skin {skin} ...", flush=True)
        skins.append((skin, run_hybridsph(BINARY, "wcsph", 1, args.end, float(skin), tmp, env,
                                          label=f"skin{skin}", overrides=args.overrides)))
    sph_base = None
    if not args.no_splishsplash:
        sph_base = splishsplash_baseline_rss()
        for method in ("wcsph", "dfsph"):
            print(f"SPlisHSPlasH {method} ...", flush=True)
            try:
                results.append(run_splishsplash(method, args.end, tmp))
            except subprocess.CalledProcessError as e:
                print(f"SPlisHSPlasH {method} failed: {e}", file=sys.stderr)
    hyb_base = baseline_rss(env)
    load_after = os.getloadavg()
    for r in results + ([before] if before else []):
        r["fig"] = figures(r, sph_base if r["solver"].startswith("SPlisHSPlasH") else hyb_base)

    text = [f"## 3D dam break, side by side (scripts/bench.py)", "",
            f"`scripts/bench.py {' '.join(a for a in sys.argv[1:])}` — cases/dam_break_3d.yaml to "
            f"t = {args.end} s, release build; hybridsph 1 rank pinned to core 0 (`taskset -c 0 "
            "mpirun -np 1`), 2 ranks to cores 0,1; SPlisHSPlasH 2.19 (pysplishsplash, float32, "
            "1 thread, Akinci boundary particles sampled on an open-top tank 1.1 dx outside the fluid, "
            "the rest distance; cubic kernel with support 2 dx; WCSPH with hybridsph's Tait "
            f"stiffness and step, B = {SPLISHSPLASH_WCSPH_STIFFNESS:.4g} Pa, dt <= "
            f"{1e3 * SPLISHSPLASH_WCSPH_DT:.4g} ms) on core 0. "
            "Wall times exclude set-up. The machine's 2 cores are shared with other sessions: "
            "wall figures carry their load, CPU seconds less so (hybridsph: user + sys of the whole "
            "process tree, set-up and mpirun included; SPlisHSPlasH: process time of the stepping "
            "loop); compare ratios within one run.", "",
            f"Density error: compression max((rho - rho0) / rho0, 0) of the fluid, sampled every "
            f"{sample_interval(args.end):g} s of simulated time (mean over particles, then over samples; max over samples). "
            "Memory: peak RSS (/usr/bin/time) over fluid + wall particles, 1-rank runs; net = minus "
            f"the process's baseline (hybridsph --version: {hyb_base / 2**20:.0f} MB"
            + (f"; python importing pysplishsplash: {sph_base / 2**20:.0f} MB" if sph_base else "")
            + "). Machine load (uptime's 1/5/15-minute averages, 2 cores): "
            f"{load_before[0]:.1f} / {load_before[1]:.1f} / {load_before[2]:.1f} before the runs, "
            f"{load_after[0]:.1f} / {load_after[1]:.1f} / {load_after[2]:.1f} after.", "",
            solver_table(results + ([before] if before else [])), "",
            memory_table(results), "",
            "### Ratios and targets", "",
            ratio_table(results), "", f"![density error against cost]({os.path.basename(PLOT)})", ""]
    if args.repeat > 1:
        text += [f"### Repeats (--repeat {args.repeat})", "",
                 f"Each hybridsph method ran {args.repeat} times on each rank count, interleaved "
                 "(1, 2, 1, 2, ...); the rows above are the fastest run of each (other sessions' "
                 "load only adds time), and so is the strong-scaling figure.", "",
                 repeat_table(results), ""]
    if args.ceiling:
        text += ["### The machine's ceiling (--ceiling)", "",
                 "After each method's runs of each repeat, the synthetic job of scripts/sync_ceiling.c "
                 "(96,350 particles' worth of perfectly balanced pair-loop work in 2,600 passes, each "
                 "pass one 64 KiB halo exchange with each neighbouring rank and one 3-integer "
                 "MPI_Allreduce: DFSPH's synchronisations to t = 0.1 s) ran on the same rank counts, "
                 "cores and MPI settings. It has no imbalance and no extra work on more ranks: its "
                 "efficiency below 100 % is the machine's at that moment.", "",
                 ceiling_table(wall_times, ceiling), ""]
    if skins:
        text += ["### Verlet skin (WCSPH, 1 rank)", "",
                 "Candidates within (1 + skin) H, rebuilt when a particle has moved more than "
                 "skin H / 2; skin 0 is the cheaper per-step build (rebuilt every step, same code: "
                 "no r^2 vector, walls without lists, positions gathered in cell order).", "",
                 skin_table(skins), ""]
    text += ["### Where the time goes (WCSPH, 1 rank, summary.json timers)", ""]
    if before:
        text += [f"Before issue 8 ({'revision ' + args.before_rev if args.before_rev else '`--before` binary'}, "
                 "the same case file):", "", phase_table(before), ""]
    w1 = next((r for r in results if r["solver"] == "hybridsph wcsph" and r["ranks"] == 1), None)
    if w1:
        text += ["Now:", "", phase_table(w1), ""]
    text = "\n".join(text)
    print(text)
    if args.write:
        plot(results + ([before] if before else []), PLOT)
        write_doc(text)
        print(f"wrote {DOC} and {PLOT}")
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
