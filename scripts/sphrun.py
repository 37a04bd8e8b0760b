"""Shared helpers of scripts/atlas.py and scripts/stability_map.py: running the binary, reading
its summary.json and snapshots, the exact references (Sod's Riemann problem, Taylor-Green,
Poiseuille start-up, the dam-break surge-front data).

Core-seconds are the CPU time (user + sys) of the whole process tree of one run (mpirun and its
ranks), from os.wait4: on this shared 2-core machine they carry the other sessions' load much
less than wall seconds do.
"""
import glob
import json
import math
import os
import shutil
import subprocess
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BINARY = os.path.join(ROOT, "build", "release", "hybridsph")
REFERENCE = os.path.join(ROOT, "data", "reference")

# The liquid methods and readings (docs/method.md, "Liquid readings"), as --set overrides.
LIQUID = {
    "wcsph": ["method.type=wcsph"],
    "pcisph": ["method.type=pcisph"],
    "dfsph": ["method.type=dfsph"],
    "hybrid eos": ["method.type=hybrid", "method.reading=eos"],
    "hybrid projection": ["method.type=hybrid", "method.reading=projection"],
    "hybrid paper": ["method.type=hybrid", "method.reading=paper"],
}
GAS = {
    "gas classical": ["method.flavour=classical"],
    "gas hybrid": ["method.flavour=hybrid"],
}


def method_type(sets):
    for s in sets:
        if s.startswith("method.type="):
            return s.split("=", 1)[1]
    return None


class Run:
    """One finished run: rc, summary (dict or None), out dir, CPU and wall seconds."""

    def __init__(self, rc, summary, out, cpu, wall, err):
        self.rc, self.summary, self.out, self.cpu, self.wall, self.err = rc, summary, out, cpu, wall, err

    @property
    def ok(self):
        return self.rc == 0 and self.summary is not None and self.summary.get("status") == "completed"

    def snapshots(self):
        return sorted(glob.glob(os.path.join(self.out, "snapshot_*.h5")))


def run(case, sets, ranks=1, tmp=None, nice=True, timeout=1800, binary=None, mpiexec=None):
    """Runs `case` with the overrides `sets` into a fresh directory under `tmp` (`binary` and
    `mpiexec`, a list, default to build/release/hybridsph and mpirun --oversubscribe)."""
    out = tempfile.mkdtemp(prefix="run_", dir=tmp)
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_btl_vader_single_copy_mechanism="none")
    cmd = (["nice"] if nice else []) + (mpiexec or ["mpirun", "--oversubscribe"]) + [
        "-np", str(ranks), binary or BINARY, case, "--output", out, "--quiet", "--overwrite"]
    for s in sets:
        cmd += ["--set", s]
    t0 = os.times()
    w0 = time.monotonic()
    p = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        stdout, stderr = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        stdout, stderr = p.communicate()
    wall = time.monotonic() - w0
    t1 = os.times()
    cpu = (t1.children_user - t0.children_user) + (t1.children_system - t0.children_system)
    summary = None
    path = os.path.join(out, "summary.json")
    if os.path.exists(path):
        try:
            with open(path) as f:
                summary = json.load(f)
        except ValueError:
            summary = None
    lines = [l for l in (stderr or "").splitlines() if l.strip()]
    err = next((l for l in lines if l.startswith("error")), lines[-1] if lines else "")
    return Run(p.returncode, summary, out, cpu, wall, err)


def pinned_mpirun(ranks, env):
    """How the benchmarks launch N ranks (scripts/bench.py, bench_ranks.py --pin): taskset to
    cores 0..N-1 and mpirun --bind-to none, with OpenMPI's mpi_yield_when_idle for N > 1 (the
    cores are shared: a rank busy-polling for its peer would take the time slice the peer
    needs). Returns the command prefix (to which -np N is added) and the environment."""
    cmd = ["taskset", "-c", ",".join(str(c) for c in range(ranks)), "mpirun", "--bind-to", "none"]
    return cmd, (dict(env, OMPI_MCA_mpi_yield_when_idle="1") if ranks > 1 else dict(env))


def build_c(src, out, flags=()):
    """`src` (a C tool of scripts/: mpi_profile.c, sync_ceiling.c) built with mpicc -O2 into
    `out`, again when the source is newer; returns `out`."""
    if not os.path.exists(out) or os.path.getmtime(out) < os.path.getmtime(src):
        os.makedirs(os.path.dirname(out), exist_ok=True)
        subprocess.run(["mpicc", "-O2", *flags, src, "-o", out], check=True)
    return out


def cleanup(r):
    shutil.rmtree(r.out, ignore_errors=True)


def read_group(path, group="fluid"):
    import h5py
    with h5py.File(path, "r") as h:
        g = h[group]
        data = {k: g[k][:] for k in g.keys()}
        data["time"] = float(h.attrs["time"])
        return data


# --- Sod: exact Riemann solution (Toro 2009, ch. 4) -----------------------------------------

def _f(p, rho, pk, c, g):
    if p > pk:  # shock
        a = 2 / ((g + 1) * rho)
        b = (g - 1) / (g + 1) * pk
        return (p - pk) * math.sqrt(a / (p + b))
    return 2 * c / (g - 1) * ((p / pk) ** ((g - 1) / (2 * g)) - 1)


def riemann_star(L, R, g):
    (rl, ul, pl), (rr, ur, pr) = L, R
    cl, cr = math.sqrt(g * pl / rl), math.sqrt(g * pr / rr)
    lo, hi = 1e-12, 10 * max(pl, pr)
    for _ in range(200):  # bisection on the monotone pressure function
        mid = 0.5 * (lo + hi)
        if _f(mid, rl, pl, cl, g) + _f(mid, rr, pr, cr, g) + ur - ul > 0:
            hi = mid
        else:
            lo = mid
    p = 0.5 * (lo + hi)
    u = 0.5 * (ul + ur) + 0.5 * (_f(p, rr, pr, cr, g) - _f(p, rl, pl, cl, g))
    return p, u


def riemann_density(L, R, g, xi):
    """Exact density at x / t = xi for the data L = (rho, u, p), R (both waves any type)."""
    (rl, ul, pl), (rr, ur, pr) = L, R
    cl, cr = math.sqrt(g * pl / rl), math.sqrt(g * pr / rr)
    p, u = riemann_star(L, R, g)
    out = np.empty_like(xi)
    gm = (g - 1) / (g + 1)
    for n, s in enumerate(xi):
        if s <= u:  # left of the contact
            if p > pl:
                sl = ul - cl * math.sqrt((g + 1) / (2 * g) * p / pl + (g - 1) / (2 * g))
                out[n] = rl if s < sl else rl * ((p / pl + gm) / (gm * p / pl + 1))
            else:
                cs = cl * (p / pl) ** ((g - 1) / (2 * g))
                if s < ul - cl:
                    out[n] = rl
                elif s > u - cs:
                    out[n] = rl * (p / pl) ** (1 / g)
                else:
                    out[n] = rl * (2 / (g + 1) + gm / cl * (ul - s)) ** (2 / (g - 1))
        else:
            if p > pr:
                sr = ur + cr * math.sqrt((g + 1) / (2 * g) * p / pr + (g - 1) / (2 * g))
                out[n] = rr if s > sr else rr * ((p / pr + gm) / (gm * p / pr + 1))
            else:
                cs = cr * (p / pr) ** ((g - 1) / (2 * g))
                if s > ur + cr:
                    out[n] = rr
                elif s < u + cs:
                    out[n] = rr * (p / pr) ** (1 / g)
                else:
                    out[n] = rr * (2 / (g + 1) - gm / cr * (ur - s)) ** (2 / (g - 1))
    return out


SOD_L, SOD_R, SOD_GAMMA = (1.0, 0.0, 1.0), (0.125, 0.0, 0.1), 1.4


def check_riemann():
    """The star state of data/reference/README.md (p*, u*, rho*_L, rho*_R)."""
    p, u = riemann_star(SOD_L, SOD_R, SOD_GAMMA)
    rho = riemann_density(SOD_L, SOD_R, SOD_GAMMA, np.array([u - 1e-9, u + 1e-9]))
    ref = (0.30313017805064707, 0.92745262004895057, 0.42631942817849544, 0.26557371170530708)
    for a, b in zip((p, u, rho[0], rho[1]), ref):
        assert abs(a - b) < 1e-9 * max(1, abs(b)), (a, b)


# --- Dam break: surge-front data -------------------------------------------------------------

def surge_front_data():
    rows = {}
    with open(os.path.join(REFERENCE, "dam_break_surge_front.csv")) as f:
        for l in f:
            if l.startswith("#") or l.startswith("source"):
                continue
            src, _, T, Z = l.strip().split(",")
            rows.setdefault(src, []).append((float(T), float(Z)))
    return {k: np.array(sorted(v)) for k, v in rows.items()}


# --- Poiseuille start-up (Morris, Fox & Zhu 1997; data/reference/README.md) -------------

def poiseuille(y, t, F, nu, d, terms=200):
    """Start-up flow between plates y = 0 and y = d driven by the body force F > 0 along x, from
    rest. The README's series is written with F/(2 nu) y (y - d), negative for F > 0 between the
    plates: it is the flow for a force along -x. For a force along +x (our case) the solution is
    its negative: u = F/(2 nu) y (d - y) - sum_n 4 F d^2 / (nu pi^3 (2n+1)^3) sin(pi y (2n+1)/d)
    exp(-(2n+1)^2 pi^2 nu t / d^2). Checked: u(y, 0) = 0 (the sine series of the parabola) and
    u -> F y (d - y) / (2 nu) as t -> infinity."""
    u = F / (2 * nu) * y * (d - y)
    for n in range(terms):
        k = 2 * n + 1
        u -= 4 * F * d * d / (nu * math.pi ** 3 * k ** 3) * np.sin(math.pi * y * k / d) * \
            math.exp(-k * k * math.pi ** 2 * nu * t / (d * d))
    return u


# --- Taylor-Green vortex ----------------------------------------------------------------------

def taylor_green_case(path, n, nu=0.01, U=1.0, L=1.0, end=0.5, support=2.6):
    """Writes a 2D Taylor-Green case, u = U sin(kx) cos(ky), v = -U cos(kx) sin(ky), k = 2 pi / L,
    in the periodic box [0, L]^2: one fluid block per particle (a block has one velocity; the
    case schema has no velocity field), so the file lists n^2 blocks. No gravity, no walls:
    the methods' reference speed is set to U (their sound speeds follow from it)."""
    dx = L / n
    k = 2 * math.pi / L
    lines = [f"# 2D Taylor-Green vortex, {n} x {n} particles, written by scripts/atlas.py",
             "# (one block per particle: blocks carry one velocity each). Analytic: the velocity",
             "# amplitude decays as U exp(-2 nu k^2 t) = U exp(-8 pi^2 nu t / L^2).",
             f"name: taylor_green_{n}", "dimension: 2",
             f"domain: {{lo: [0.0, 0.0], hi: [{L!r}, {L!r}]}}", "periodic: [x, y]",
             f"resolution: {{dx: {dx!r}}}", f"kernel: {{type: cubic, support: {support}}}",
             f"material: {{rho0: 1000.0, viscosity: {nu!r}}}",
             f"method: {{type: wcsph, v_ref: {U!r}}}", f"time: {{end: {end!r}, cfl: 0.25}}",
             "output: {interval: 0.0, fields: [velocity, density, pressure]}",
             "effects: {viscosity: {model: laminar}}", "fluid:"]
    for i in range(n):
        for j in range(n):
            x, y = (i + 0.5) * dx, (j + 0.5) * dx
            u = U * math.sin(k * x) * math.cos(k * y)
            v = -U * math.cos(k * x) * math.sin(k * y)
            lines.append(f"  - {{box: {{lo: [{i * dx!r}, {j * dx!r}], hi: [{(i + 1) * dx!r}, "
                         f"{(j + 1) * dx!r}]}}, velocity: [{u:.15g}, {v:.15g}]}}")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def taylor_green_amplitude(snap, L=1.0):
    """Least-squares amplitude A of the Taylor-Green mode in the snapshot's velocity field."""
    x, v = snap["position"], snap["velocity"]
    k = 2 * math.pi / L
    su = np.sin(k * x[:, 0]) * np.cos(k * x[:, 1])
    sv = -np.cos(k * x[:, 0]) * np.sin(k * x[:, 1])
    return float((v[:, 0] @ su + v[:, 1] @ sv) / (su @ su + sv @ sv))


def fit_order(h, e):
    """Observed order p of e ~ h^p (least squares in log-log); None with < 2 usable points."""
    pts = [(math.log(a), math.log(b)) for a, b in zip(h, e) if a and b and b > 0 and math.isfinite(b)]
    if len(pts) < 2:
        return None
    xs, ys = np.array(pts).T
    return float(np.polyfit(xs, ys, 1)[0])


def pareto(points):
    """Indices of the non-dominated points among (cost, error) pairs (lower is better in both)."""
    idx = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], math.inf
    for i in idx:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front
