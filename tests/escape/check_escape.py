#!/usr/bin/python3
"""Fluid that leaves the domain (docs/running.md, "Fluid that leaves the domain is removed"): removed
when it left through an open side or over a wall, the run stopped when it went through a wall.
Runs the real binary under MPI.

  removed    shot_top_2d.yaml on 1 and on N ranks (two particles thrown out: one up through
             the open top, removed at t ~ 0.037 s, one over the x+ wall, removed at t ~ 0.092 s):
             exit status 0; two progress lines "removed 1 fluid particle ... past side y+
             (open)" and "... past side x+ (over its wall)", in that order; the summary line;
             summary.json "removed" holds 2 particles and their initial mass (from the first
             snapshot: they are the first blocks', ids 0 and 1, so the pool's ids shift),
             "particles" the fluid left, the mass drift of the booked budget (domain + removed)
             is at rounding level; every snapshot's fluid rows equal the count its .xmf and
             series.xmf announce, ids are 0 .. n - 1, the counts fall by one at each removal;
             the 1- and N-rank snapshots are bitwise equal (every dataset but rank).
  restart    the same on 1 rank with a checkpoint before both removals (t ~ 0.035 s) and one
             between them (t ~ 0.07 s); each continued on N ranks (--restart in a copy of the
             folder) ends in a final snapshot bitwise equal to the uninterrupted run's, with
             the same summary "removed".
  wall       shot_wall_2d.yaml: the particle jumps the walled top: exit status 3, one
             "error: the run diverged" line saying "it left the domain through a wall",
             summary.json "status": "diverged".
  stop       shot_top_2d.yaml with --set escape=stop, on 1 and on N ranks: the run stops where
             the first particle would have been removed (the one thrown up, past side y+ at
             t ~ 0.037 s, on the same step on both rank counts): exit status 3, one "error: the
             run stopped at step S" line naming fluid particle 1, "past side y+ (open)" and
             "escape: stop", no removal line; summary.json "status": "escaped", "removed" 0
             particles, "particles" the scene's fluid.

Usage: check_escape.py --binary PATH --cases DIR [--ranks N] [-- MPIEXEC [ARGS...]]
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

import h5py
import numpy as np

MPI_ENV = {
    "OMPI_ALLOW_RUN_AS_ROOT": "1",
    "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
    "OMPI_MCA_rmaps_base_oversubscribe": "1",
}


class Checker:
    def __init__(self, mpiexec, binary):
        self.mpiexec, self.binary = mpiexec, binary
        self.failed = []

    def run(self, ranks, args):
        cmd = self.mpiexec + ["-n", str(ranks), self.binary] + args
        proc = subprocess.run(cmd, env=dict(os.environ, **MPI_ENV), capture_output=True,
                              text=True, timeout=300)
        proc.cmd = " ".join(cmd)
        return proc

    def check(self, name, problems, proc=None):
        if problems and proc is not None:
            problems += ["command: " + proc.cmd, f"exit status {proc.returncode}",
                         "stdout:\n" + proc.stdout[-3000:], "stderr:\n" + proc.stderr[-3000:]]
        print(f"{'FAIL' if problems else 'ok  '}  {name}", flush=True)
        for p in problems:
            print("      " + p.replace("\n", "\n      "))
        if problems:
            self.failed.append(name)


def snapshots(out):
    return sorted(glob.glob(os.path.join(out, "snapshot_*.h5")))


def xmf_counts(text):
    """The particle counts of the grids of an .xmf file, in order (Topology NumberOfElements)."""
    return [int(n) for n in re.findall(r'TopologyType="Polyvertex" NumberOfElements="(\d+)"', text)]


def check_layout(out, problems):
    """Each snapshot's fluid rows against its .xmf, series.xmf and its ids; returns the counts."""
    files = snapshots(out)
    with open(os.path.join(out, "series.xmf")) as f:
        series = xmf_counts(f.read())
    if len(series) != len(files):
        problems.append(f"series.xmf has {len(series)} grids for {len(files)} snapshots")
    counts = []
    for k, name in enumerate(files):
        with h5py.File(name, "r") as h:
            rows = h["fluid/position"].shape[0]
            ids = h["fluid/id"][:]
            for ds in h["fluid"]:
                if h["fluid"][ds].shape[0] != rows:
                    problems.append(f"{name}: fluid/{ds} has {h['fluid'][ds].shape[0]} rows, "
                                    f"position {rows}")
            if int(h.attrs["n_fluid"]) != rows:
                problems.append(f"{name}: attribute n_fluid {h.attrs['n_fluid']}, rows {rows}")
        if not np.array_equal(ids, np.arange(rows)):
            problems.append(f"{name}: fluid ids are not 0 .. {rows - 1}")
        with open(name[:-3] + ".xmf") as f:
            own = xmf_counts(f.read())
        if not own or own[0] != rows:
            problems.append(f"{name[:-3]}.xmf announces {own[:1]} fluid particles, the file "
                            f"holds {rows}")
        if k < len(series) and series[k] != rows:
            problems.append(f"series.xmf announces {series[k]} fluid particles for {name}, "
                            f"the file holds {rows}")
        counts.append(rows)
    return counts


def same_files(a, b, problems, what):
    """Every dataset but rank (the writer's rank) and every root attribute bitwise equal."""
    with h5py.File(a, "r") as ha, h5py.File(b, "r") as hb:
        for group in ("fluid", "wall"):
            if (group in ha) != (group in hb):
                problems.append(f"{what}: group {group} in one file only")
                continue
            if group not in ha:
                continue
            for ds in ha[group]:
                if ds == "rank":
                    continue
                x, y = ha[group][ds][:], hb[group][ds][:]
                if x.shape != y.shape or x.tobytes() != y.tobytes():
                    problems.append(f"{what}: {group}/{ds} differs ({os.path.basename(a)}: "
                                    f"shape {x.shape}, {os.path.basename(b)}: shape {y.shape})")
        for key in ("time", "step"):
            if ha.attrs[key] != hb.attrs[key]:
                problems.append(f"{what}: {key} {ha.attrs[key]} vs {hb.attrs[key]}")


def check_removed(c, cases, ranks, scratch):
    case = os.path.join(cases, "shot_top_2d.yaml")
    outs = {}
    for n in (1, ranks):
        out = os.path.join(scratch, f"top_np{n}")
        proc = c.run(n, [case, "--output", out])
        problems = []
        if proc.returncode != 0:
            problems.append(f"exit status {proc.returncode}, expected 0")
        lines = [l for l in proc.stdout.splitlines() if "removed 1 fluid particle" in l]
        if len(lines) != 2 or "past side y+ (open)" not in lines[0] or \
                "past side x+ (over its wall)" not in lines[1]:
            problems.append(f"expected the progress lines 'removed 1 fluid particle ... past "
                            f"side y+ (open)' and '... past side x+ (over its wall)', found "
                            f"{lines}")
        if "removed, having left the domain: 2 fluid particles" not in proc.stdout:
            problems.append("the summary lacks 'removed, having left the domain: 2 fluid "
                            "particles'")
        if not problems:
            counts = check_layout(out, problems)
            with open(os.path.join(out, "summary.json")) as f:
                s = json.load(f)
            with h5py.File(snapshots(out)[0], "r") as h:
                mass0 = h["fluid/mass"][:]  # the case writes the mass column
                first_rows = h["fluid/position"].shape[0]
            if s["status"] != "completed":
                problems.append(f"status {s['status']!r}")
            if s["removed"]["fluid"] != 2:
                problems.append(f"summary removed.fluid {s['removed']['fluid']}, expected 2")
            if s["particles"]["fluid"] != first_rows - 2:
                problems.append(f"summary particles.fluid {s['particles']['fluid']}, expected "
                                f"{first_rows - 2} (the first snapshot's {first_rows} less 2)")
            thrown = mass0[1] + mass0[0]  # removed in this order (booked in id order each)
            if s["removed"]["mass"] != thrown:
                problems.append(f"removed mass {s['removed']['mass']!r}, the thrown particles' "
                                f"{thrown!r}")
            if abs(s["drift"]["mass"]) > 1e-12:
                problems.append(f"mass drift of the booked budget {s['drift']['mass']}")
            # snapshots every 0.025 s, removals at ~0.037 s and ~0.092 s
            expected = [first_rows, first_rows, first_rows - 1, first_rows - 1, first_rows - 2]
            if counts != expected:
                problems.append(f"fluid rows per snapshot {counts}, expected {expected}")
            print(f"      np{n}: fluid rows per snapshot {counts}; removed "
                  f"{s['removed']['fluid']} particles, {s['removed']['mass']:.6g} kg "
                  f"({100 * s['removed']['mass_share']:.3g} %), {s['removed']['energy']:.6g} J")
            for l in lines:
                print("        " + l.strip())
        c.check(f"removed (np{n})", problems, proc)
        outs[n] = out
    problems = []
    a, b = snapshots(outs[1]), snapshots(outs[ranks])
    if len(a) != len(b):
        problems.append(f"{len(a)} snapshots on 1 rank, {len(b)} on {ranks}")
    for x, y in zip(a, b):
        same_files(x, y, problems, f"1 vs {ranks} ranks, {os.path.basename(x)}")
    c.check(f"removed: 1 and {ranks} ranks bitwise equal ({len(a)} snapshots)", problems)


def check_restart(c, cases, ranks, scratch):
    case = os.path.join(cases, "shot_top_2d.yaml")
    out = os.path.join(scratch, "ckpt")
    proc = c.run(1, [case, "--output", out, "--quiet", "--set", "output.checkpoint_interval=0.035"])
    problems = []
    if proc.returncode != 0:
        problems.append(f"exit status {proc.returncode}")
    checkpoints = sorted(glob.glob(os.path.join(out, "checkpoint_*.h5")))
    if len(checkpoints) != 2:
        problems.append(f"checkpoints {checkpoints}, expected 2 (t ~ 0.035 s and 0.07 s)")
    c.check("restart: the run with checkpoints", problems, proc)
    if problems:
        return
    with open(os.path.join(out, "summary.json")) as f:
        removed = json.load(f)["removed"]
    final = snapshots(out)[-1]
    for ckpt in checkpoints:
        with h5py.File(ckpt, "r") as h:
            rows, t = h["fluid/position"].shape[0], float(h.attrs["time"])
        copy = os.path.join(scratch, "restart_" + os.path.basename(ckpt)[:-3])
        shutil.copytree(out, copy)
        proc = c.run(ranks, ["--restart", os.path.join(copy, os.path.basename(ckpt)), "--quiet"])
        problems = []
        if proc.returncode != 0:
            problems.append(f"exit status {proc.returncode}")
        else:
            check_layout(copy, problems)
            same_files(final, snapshots(copy)[-1], problems, "final snapshot")
            with open(os.path.join(copy, "summary.json")) as f:
                again = json.load(f)["removed"]
            if again != removed:
                problems.append(f"summary removed {again}, uninterrupted {removed}")
        c.check(f"restart from {os.path.basename(ckpt)} (t = {t:.4g} s, {rows} fluid rows) on "
                f"{ranks} ranks: final snapshot bitwise the uninterrupted run's", problems, proc)


def check_wall(c, cases, ranks):
    out = tempfile.mkdtemp(prefix="hybridsph_escape_wall_")
    proc = c.run(ranks, [os.path.join(cases, "shot_wall_2d.yaml"), "--output", out, "--quiet",
                         "--overwrite"])
    problems = []
    if proc.returncode != 3:
        problems.append(f"exit status {proc.returncode}, expected 3")
    errors = [l for l in proc.stderr.splitlines() if l.startswith("error: ")]
    if len(errors) != 1 or not errors[0].startswith("error: the run diverged at step ") or \
            "it left the domain through a wall" not in errors[0]:
        problems.append(f"expected one 'error: the run diverged ... it left the domain through "
                        f"a wall' line, found {errors}")
    summary = os.path.join(out, "summary.json")
    if not os.path.exists(summary) or json.load(open(summary)).get("status") != "diverged":
        problems.append("summary.json status is not 'diverged'")
    c.check(f"wall: through a walled side the run stops (np{ranks})", problems, proc)
    shutil.rmtree(out, ignore_errors=True)


def check_stop(c, cases, ranks):
    steps = {}
    for n in (1, ranks):
        out = tempfile.mkdtemp(prefix="hybridsph_escape_stop_")
        proc = c.run(n, [os.path.join(cases, "shot_top_2d.yaml"), "--output", out, "--overwrite",
                         "--set", "escape=stop"])
        problems = []
        if proc.returncode != 3:
            problems.append(f"exit status {proc.returncode}, expected 3")
        errors = [l for l in proc.stderr.splitlines() if l.startswith("error: ")]
        m = re.match(r"error: the run stopped at step (\d+), ", errors[0]) if len(errors) == 1 else None
        if not m or "fluid particle 1 left the domain past side y+ (open)" not in errors[0] or \
                "escape: stop" not in errors[0]:
            problems.append(f"expected one 'error: the run stopped at step S, ...: fluid particle 1 "
                            f"left the domain past side y+ (open) ... escape: stop' line, found {errors}")
        else:
            steps[n] = int(m.group(1))
        if "removed 1 fluid particle" in proc.stdout:
            problems.append("a removal line under escape: stop")
        summary = os.path.join(out, "summary.json")
        s = json.load(open(summary)) if os.path.exists(summary) else {}
        if s.get("status") != "escaped":
            problems.append(f"summary.json status {s.get('status')!r}, expected 'escaped'")
        elif s["removed"]["fluid"] != 0:
            problems.append(f"summary removed.fluid {s['removed']['fluid']}, expected 0")
        else:
            with h5py.File(snapshots(out)[0], "r") as h:
                rows = h["fluid/position"].shape[0]
            if s["particles"]["fluid"] != rows:
                problems.append(f"summary particles.fluid {s['particles']['fluid']}, the scene's {rows}")
        if not problems:
            print("      " + errors[0].strip())
        c.check(f"stop: escape: stop stops the run where the removal was (np{n})", problems, proc)
        shutil.rmtree(out, ignore_errors=True)
    if len(steps) == 2 and steps[1] != steps[ranks]:
        c.check(f"stop: the same step on 1 and {ranks} ranks",
                [f"step {steps[1]} on 1 rank, {steps[ranks]} on {ranks}"])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", required=True)
    ap.add_argument("--cases", required=True)
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("mpiexec", nargs="*")
    a = ap.parse_args()
    c = Checker(a.mpiexec or ["mpiexec", "--oversubscribe"], a.binary)
    with tempfile.TemporaryDirectory(prefix="hybridsph_escape_") as scratch:
        check_removed(c, a.cases, a.ranks, scratch)
        check_restart(c, a.cases, a.ranks, scratch)
        check_wall(c, a.cases, a.ranks)
        check_stop(c, a.cases, a.ranks)
    if c.failed:
        sys.exit(f"FAILED: {', '.join(c.failed)}")


if __name__ == "__main__":
    main()
