#!/usr/bin/env python3
"""Runs the real hybridsph binary under MPI on runs that must fail cleanly, and checks how.

Scenarios (each asserts the exit status and the message, printed once on stderr):
  * diverged_dt: the dam break with a fixed dt far above the CFL step blows up within a few
    steps. Exit status 3, one "error: the run diverged at step N" line naming the particle,
    summary.json with "status": "diverged", no snapshot of the diverged state (every snapshot
    file left is listed in series.xmf), no .tmp file.
  * diverged_energy: the hybrid dam break with eta = 1e-6 (a stiff pair potential) gains
    energy: exit status 3, the message names the energy budget.
  * dt_warning: --validate with a fixed dt above the CFL step warns once (exit status 0).
  * fixed_dt_over_limit: DFSPH on the dam break with a fixed dt below its step at rest but
    above the step limit its wall approach sets once the surge runs along the floor: the run
    completes (exit 0), one "warning: step N" line names the phase whose limit the fixed step
    overrides, and summary.json counts those steps (fixed_dt_steps_over) and gives the ratio
    (fixed_dt_ratio, above 1). Half that dt: no such warning, no step over.
  * used_folder: a second run into the folder of a first one is refused (exit status 2,
    nothing touched); with --overwrite it runs, and the first run's extra snapshots are gone.
  * foreign_folder: a folder holding other files is refused, with --overwrite too.
  * full_disk: a run whose output folder is on a tiny tmpfs (mounted here, root only) exits
    non-zero with one message and leaves no .tmp file. Printed as "skip" with the reason where
    the mount is not allowed.

Usage: check_run_failures.py --binary PATH --cases DIR [--ranks N] [-- MPIEXEC [ARGS...]]
Standard library only.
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

from tally import Tally  # tests/cli/tally.py, beside this file

MPI_ENV = {
    "OMPI_ALLOW_RUN_AS_ROOT": "1",
    "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
    "OMPI_MCA_rmaps_base_oversubscribe": "1",
}
TIMEOUT = 300
EXIT_BAD_INPUT, EXIT_DIVERGED = 2, 3


class Checker(Tally):
    def __init__(self, mpiexec, ranks, binary, cases, scratch):
        super().__init__()
        self.mpiexec, self.ranks, self.binary = mpiexec, ranks, binary
        self.cases, self.scratch = cases, scratch
        self.skipped = []

    def run(self, case, out, *extra, timeout=TIMEOUT):
        cmd = self.mpiexec + ["-n", str(self.ranks), self.binary, case, "--quiet"]
        if out:
            cmd += ["--output", out]
        cmd += list(extra)
        proc = subprocess.run(cmd, env=dict(os.environ, **MPI_ENV), capture_output=True,
                              text=True, timeout=timeout, cwd=self.scratch)
        proc.cmd = " ".join(cmd)
        return proc


def one_error(proc, prefix, problems):
    """Exactly one 'error: ' in the whole output, on stderr, starting with `prefix`."""
    text = proc.stdout + proc.stderr
    count = text.count("error: ")
    if count != 1:
        problems.append(f"'error: ' printed {count} times, expected once")
    errors = [l for l in proc.stderr.splitlines() if l.startswith("error: ")]
    if not errors or not errors[0].startswith(prefix):
        problems.append(f"no stderr line starting with '{prefix}'")
    return errors[0] if errors else ""


def no_tmp(out, problems):
    left = glob.glob(os.path.join(out, "*.tmp"))
    if left:
        problems.append(f".tmp files left behind: {left}")


def check_diverged(c, name, case, extra, expect_text):
    out = os.path.join(c.scratch, name)
    proc = c.run(case, out, *extra)
    problems = []
    if proc.returncode != EXIT_DIVERGED:
        problems.append(f"exit status {proc.returncode}, expected {EXIT_DIVERGED}")
    msg = one_error(proc, "error: the run diverged at step ", problems)
    if expect_text not in msg:
        problems.append(f"message lacks '{expect_text}': {msg}")
    try:
        with open(os.path.join(out, "summary.json"), encoding="utf-8") as f:
            summary = json.load(f)
        if summary.get("status") != "diverged":
            problems.append(f"summary.json status {summary.get('status')!r}, expected 'diverged'")
    except (OSError, ValueError) as e:
        problems.append(f"summary.json unreadable: {e}")
    series = open(os.path.join(out, "series.xmf"), encoding="utf-8").read() \
        if os.path.exists(os.path.join(out, "series.xmf")) else ""
    for h5 in glob.glob(os.path.join(out, "snapshot_*.h5")):
        if os.path.basename(h5) not in series:
            problems.append(f"{os.path.basename(h5)} is not in series.xmf")
    no_tmp(out, problems)
    c.record(name, problems, proc)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--binary", required=True)
    parser.add_argument("--cases", required=True, help="the repository's cases/ folder")
    parser.add_argument("--ranks", type=int, default=2)
    parser.add_argument("mpiexec", nargs="*")
    args = parser.parse_args()
    mpiexec = args.mpiexec or ["mpiexec", "--oversubscribe"]
    scratch = tempfile.mkdtemp(prefix="hybridsph_runfail_")
    c = Checker(mpiexec, args.ranks, os.path.abspath(args.binary), args.cases, scratch)
    dam = os.path.join(os.path.abspath(args.cases), "dam_break_2d.yaml")
    good = os.path.join(here, "good.yaml")
    try:
        # A fixed dt 96 times the CFL step: within three steps particles are driven into the
        # walls, whose force (docs/method.md, "Walls") books the energy that the energy watchdog
        # sees at step 2 (before the wall force, particles left the tank at step 3).
        check_diverged(c, "diverged_dt", dam, ["--set", "time.dt=0.01", "--set", "time.end=0.1",
                                              "--set", "output.interval=0.01"],
                       "the run diverged at step 2")
        # The paper's hybrid reading with eta = 1e-6: its pair potential is a million times too stiff for the
        # CFL step of its own c0 and gains energy from the first steps.
        check_diverged(c, "diverged_energy", dam,
                       ["--set", "method.type=hybrid", "--set", "method.reading=paper", "--set",
                        "method.eta=1e-6", "--set", "time.end=0.005"], "energy budget")

        proc = c.run(dam, None, "--validate", "--set", "time.dt=0.01")
        problems = []
        if proc.returncode != 0:
            problems.append(f"exit status {proc.returncode}, expected 0")
        warnings = [l for l in proc.stderr.splitlines() if l.startswith("warning: ")]
        if len(warnings) != 1 or "times the CFL step" not in warnings[0]:
            problems.append(f"expected one CFL warning, got {warnings}")
        c.record("dt_warning", problems, proc)

        # A fixed dt the run's own limits undercut later on (docs/method.md, "A fixed step and
        # the wall force"): warned once, counted in the summary.
        for dt, over in (("0.002", True), ("0.001", False)):
            name = "fixed_dt_over_limit" if over else "fixed_dt_within_limit"
            out = os.path.join(scratch, name)
            proc = c.run(dam, out, "--set", "method.type=dfsph", "--set", "resolution.dx=0.04",
                         "--set", f"time.dt={dt}", "--set", "time.end=0.5", "--set",
                         "output.interval=0.5")
            problems = []
            if proc.returncode != 0:
                problems.append(f"exit status {proc.returncode}, expected 0")
            warned = [l for l in proc.stderr.splitlines() if l.startswith("warning: step ")]
            try:
                with open(os.path.join(out, "summary.json"), encoding="utf-8") as f:
                    counters = json.load(f)["counters"]
                steps_over = counters["fixed_dt_steps_over"]["total"]
                ratio = counters["fixed_dt_ratio"]["max"]
            except (OSError, ValueError, KeyError) as e:
                problems.append(f"summary.json lacks the fixed-step counters: {e}")
                steps_over, ratio = None, None
            if over:
                if len(warned) != 1 or "phase dfsph-density" not in warned[0]:
                    problems.append(f"expected one step warning naming dfsph-density: {warned}")
                if steps_over is not None and not (steps_over >= 1 and ratio > 1.0):
                    problems.append(f"fixed_dt_steps_over total {steps_over}, ratio max {ratio}: "
                                    "expected steps over the limit")
            else:
                if warned:
                    problems.append(f"unexpected step warning: {warned}")
                if steps_over is not None and not (steps_over == 0 and ratio <= 1.0):
                    problems.append(f"fixed_dt_steps_over total {steps_over}, ratio max {ratio}: "
                                    "expected none")
            c.record(name, problems, proc)

        # A used folder: refused, then replaced with --overwrite.
        out = os.path.join(scratch, "used")
        first = c.run(good, out, "--set", "output.interval=0.002")
        before = sorted(os.listdir(out)) if os.path.isdir(out) else []
        again = c.run(good, out)
        problems = []
        if first.returncode != 0:
            problems.append(f"first run: exit status {first.returncode}")
        if again.returncode != EXIT_BAD_INPUT:
            problems.append(f"second run: exit status {again.returncode}, expected 2")
        msg = one_error(again, f"error: --output {out}: the folder cannot be used", problems)
        if "earlier run" not in msg:
            problems.append(f"message does not say the folder holds an earlier run: {msg}")
        if sorted(os.listdir(out)) != before:
            problems.append("the refused run changed the folder")
        c.record("used_folder_refused", problems, again)

        over = c.run(good, out, "--overwrite", "--set", "output.interval=0")
        problems = []
        if over.returncode != 0:
            problems.append(f"--overwrite run: exit status {over.returncode}")
        snaps = sorted(glob.glob(os.path.join(out, "snapshot_*.h5")))
        if len(snaps) != 2:  # interval 0: the first and the last state only
            problems.append(f"{len(snaps)} snapshots after --overwrite, expected 2 (stale files "
                            f"of the first run left?): {[os.path.basename(s) for s in snaps]}")
        c.record("used_folder_overwrite", problems, over)

        foreign = os.path.join(scratch, "foreign")
        os.makedirs(foreign)
        open(os.path.join(foreign, "notes.txt"), "w").write("mine\n")
        proc = c.run(good, foreign, "--overwrite")
        problems = []
        if proc.returncode != EXIT_BAD_INPUT:
            problems.append(f"exit status {proc.returncode}, expected 2")
        msg = one_error(proc, f"error: --output {foreign}: the folder cannot be used", problems)
        if "not a hybridsph run" not in msg:
            problems.append(f"message does not say the files are not a run's: {msg}")
        if sorted(os.listdir(foreign)) != ["notes.txt"]:
            problems.append(f"the folder was changed: {sorted(os.listdir(foreign))}")
        c.record("foreign_folder", problems, proc)

        # A full disk: a 96 KiB tmpfs holds the marker and little else.
        mnt = os.path.join(scratch, "full")
        os.makedirs(mnt)
        mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=96k", "tmpfs", mnt],
                                 capture_output=True, text=True)
        if mounted.returncode != 0:
            c.skipped.append(f"full_disk (cannot mount a tmpfs: {mounted.stderr.strip()})")
        else:
            try:
                out = os.path.join(mnt, "run")
                problems = []
                try:
                    proc = c.run(dam, out, "--set", "time.end=0.002", "--set",
                                 "output.interval=0.0005", timeout=60)
                except subprocess.TimeoutExpired:
                    problems.append("the run hangs on a full disk (killed after 60 s)")
                    c.record("full_disk", problems)
                    raise
                if proc.returncode == 0:
                    problems.append("exit status 0 on a full disk")
                one_error(proc, "error: ", problems)
                no_tmp(out, problems)
                c.record("full_disk", problems, proc)
            except subprocess.TimeoutExpired:
                pass
            finally:
                subprocess.run(["umount", "-l", mnt], capture_output=True)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    for s in c.skipped:
        print(f"skip  {s}")
    return c.summary()


if __name__ == "__main__":
    sys.exit(main())
