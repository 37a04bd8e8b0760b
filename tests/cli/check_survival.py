#!/usr/bin/env python3
"""Runs the real hybridsph binary on what a run must survive or refuse cleanly.

Scenarios (each asserts the exit status, the message, and what the folder holds after):
  * tiny_interval_*: output.interval (checkpoint_interval) below time.end / 1e12 is refused at
    validation (exit 2, one message naming the key, no folder written); the schedule once spun
    forever after the first snapshot. An interval below the step but above that bound runs to
    time.max_steps, warned once, a snapshot every step.
Every run has its own short timeout: a hang fails the check instead of the suite.

Usage: check_survival.py --binary PATH --case good.yaml [--ranks N] [-- MPIEXEC [ARGS...]]
Standard library only.
"""

import argparse
import os
import shutil
import subprocess
import sys
import tempfile

MPI_ENV = {
    "OMPI_ALLOW_RUN_AS_ROOT": "1",
    "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
    "OMPI_MCA_rmaps_base_oversubscribe": "1",
}
TIMEOUT = 60
EXIT_BAD_INPUT = 2


class Checker:
    def __init__(self, args, scratch):
        self.mpiexec = args.mpiexec or ["mpiexec", "--oversubscribe"]
        self.ranks, self.binary, self.case = args.ranks, os.path.abspath(args.binary), args.case
        self.scratch = scratch
        self.failed, self.passed = [], []

    def run(self, *words, ranks=None, timeout=TIMEOUT):
        """The binary on `ranks` ranks (1: without mpiexec) with these words; a run still going
        after `timeout` seconds is killed and reported as hung (returncode None)."""
        ranks = self.ranks if ranks is None else ranks
        cmd = ([self.binary] if ranks == 1 else self.mpiexec + ["-n", str(ranks), self.binary])
        cmd += [str(w) for w in words]
        try:
            proc = subprocess.run(cmd, env=dict(os.environ, **MPI_ENV), capture_output=True,
                                  text=True, timeout=timeout, cwd=self.scratch)
        except subprocess.TimeoutExpired as e:
            proc = subprocess.CompletedProcess(cmd, None, e.stdout or "", e.stderr or "")
            if isinstance(proc.stdout, bytes):
                proc.stdout, proc.stderr = proc.stdout.decode(), proc.stderr.decode()
        proc.cmd = " ".join(cmd)
        return proc

    def fresh(self, name):
        out = os.path.join(self.scratch, name)
        shutil.rmtree(out, ignore_errors=True)
        return out

    def record(self, name, problems, proc=None):
        if problems:
            if proc is not None:
                problems.append("command: " + proc.cmd)
                problems.append(f"exit status {proc.returncode}")
                problems.append("stderr:\n" + proc.stderr.rstrip())
            self.failed.append(name)
        else:
            self.passed.append(name)
        print(f"{'FAIL' if problems else 'ok  '}  {name}", flush=True)
        for p in problems:
            print("      " + p.replace("\n", "\n      "))


def refused(proc, status, needle, problems):
    """Exit `status`, exactly one 'error: ' line, on stderr, containing `needle`."""
    if proc.returncode is None:
        problems.append("hung (killed after its timeout)")
        return
    if proc.returncode != status:
        problems.append(f"exit status {proc.returncode}, expected {status}")
    errors = [l for l in (proc.stdout + proc.stderr).splitlines() if "error: " in l]
    if len(errors) != 1 or needle not in errors[0]:
        problems.append(f"expected one error line containing {needle!r}, got {errors}")


def check_tiny_intervals(c):
    for key, value in (("output.interval", "1e-300"), ("output.interval", "1e-17"),
                       ("output.interval", "1e-20"), ("output.checkpoint_interval", "1e-300")):
        out = c.fresh("tiny")
        proc = c.run(c.case, "--quiet", "--output", out, "--set", f"{key}={value}",
                     "--set", "time.max_steps=5", timeout=30)
        problems = []
        refused(proc, EXIT_BAD_INPUT, f"--set {key}", problems)
        if os.path.exists(out):
            problems.append(f"{out} was created")
        c.record(f"tiny_interval_{key.split('.')[1]}_{value}", problems, proc)
    # Below the step, above the bound: runs, a snapshot (checkpoint) every step.
    out = c.fresh("short")
    proc = c.run(c.case, "--quiet", "--output", out, "--set", "output.interval=1e-13",
                 "--set", "output.checkpoint_interval=1e-13", "--set", "time.max_steps=4",
                 timeout=30)
    problems = []
    if proc.returncode != 0:
        problems.append(f"exit status {proc.returncode}, expected 0")
    warnings = [l for l in proc.stderr.splitlines() if l.startswith("warning: ")]
    if len(warnings) != 2 or not all("shorter than the run's first step" in w for w in warnings):
        problems.append(f"expected two warnings on the intervals, got {warnings}")
    snapshots = [f for f in os.listdir(out) if f.startswith("snapshot_") and f.endswith(".h5")] \
        if os.path.isdir(out) else []
    if len(snapshots) != 5:
        problems.append(f"expected 5 snapshots (steps 0-4), found {sorted(snapshots)}")
    c.record("short_interval_every_step", problems, proc)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--binary", required=True)
    parser.add_argument("--case", required=True, help="tests/cli/good.yaml")
    parser.add_argument("--ranks", type=int, default=2)
    parser.add_argument("mpiexec", nargs="*")
    args = parser.parse_args()
    args.case = os.path.abspath(args.case)
    scratch = tempfile.mkdtemp(prefix="hybridsph_survival_")
    c = Checker(args, scratch)
    try:
        check_tiny_intervals(c)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    print(f"{len(c.passed)} passed, {len(c.failed)} failed")
    return 1 if c.failed else 0


if __name__ == "__main__":
    sys.exit(main())
