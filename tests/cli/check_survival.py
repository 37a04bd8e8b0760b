#!/usr/bin/env python3
"""Runs the real hybridsph binary on what a run must survive or refuse cleanly.

Scenarios (each asserts the exit status, the message, and what the folder holds after):
  * tiny_interval_*: output.interval (checkpoint_interval) below time.end / 1e12 is refused at
    validation (exit 2, one message naming the key, no folder written); the schedule once spun
    forever after the first snapshot. An interval below the step but above that bound runs to
    time.max_steps, warned once, a snapshot every step.
  * damaged_*: a checkpoint with 4 KiB of 0xff in its middle, flipped bytes in a dataset, a NaN
    in fluid/position_at_build, a negative mass, duplicate ids (and a negative mass in a
    checkpoint without checksums, as an older one) is refused by --restart: exit 2, one message,
    the folder untouched (same files, sizes, times); the checkpoint before it still restarts.
  * foreign_checkpoint: run B's checkpoint copied into run A's folder is refused by --restart
    (exit 2, the message names both runs' ids, A's folder untouched); the marker and every
    checkpoint carry the run id and the case hash.
  * folder_race: two runs started together into one new folder: one runs, the other is refused
    (exit 2), and every snapshot in the folder is the winner's.
  * restart_read_only: a restart whose folder is read-only (a tmpfs remounted read-only; root
    only, else "skip") is refused before computing: exit 2, one message, no HDF5 diagnostics.
  * restart_folder_path: --restart given a folder says it is a folder, not "no such file".
  * case_not_regular: /dev/zero as the case file is refused at once (exit 2), as is a case file
    above 16 MiB.
  * messages: --set fluid[0].pressure against an initial: hydrostatic from --set names the
    --set (not "line -1"); a fresh run into a read-only folder gives the system's reason (not
    "Success"); more ranks than cell layers is one line without the usage text;
    walls.repulsion_range takes (0, 2]; --output '' is refused.
  * memory_*: the estimate counts the cell grid (a 1000 x 1000 domain holding 100 particles is
    refused under --max-memory 1, by --validate and by a run, which writes nothing); a
    kernel.support of 1e4 or 1e6 is refused at once (exit 2) instead of bad_alloc or a hang.
    --max-memory is enforced while running: a run whose peak resident set passes it (0.01 GB:
    any process) writes a checkpoint and stops with exit 5, summary.json "status": "memory".
  * long_step_sigterm: SIGTERM to Open MPI's mpirun during a PCISPH step of 2-4 s
    (min_iterations 8000, 2 ranks): with --mca odls_base_sigkill_timeout 8 the ranks finish the
    step and checkpoint (summary.json "interrupted"); by default mpirun kills them 2 s after
    forwarding the signal and the checkpoint is lost. Skipped under another MPI.
Every run has its own short timeout: a hang fails the check instead of the suite.

Usage: check_survival.py --binary PATH --case good.yaml [--ranks N] [-- MPIEXEC [ARGS...]]
Standard library only.
"""

import argparse
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

from tally import Tally  # tests/cli/tally.py, beside this file

MPI_ENV = {
    "OMPI_ALLOW_RUN_AS_ROOT": "1",
    "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
    "OMPI_MCA_rmaps_base_oversubscribe": "1",
}
TIMEOUT = 60
EXIT_BAD_INPUT = 2


class Checker(Tally):
    def __init__(self, args, scratch):
        super().__init__()
        self.mpiexec = args.mpiexec or ["mpiexec", "--oversubscribe"]
        self.ranks, self.binary, self.case = args.ranks, os.path.abspath(args.binary), args.case
        self.scratch = scratch

    def run(self, *words, ranks=None, timeout=TIMEOUT):
        """The binary on `ranks` ranks (1: without mpiexec) with these words; a run still going
        after `timeout` seconds is killed and reported as hung (returncode None)."""
        ranks = self.ranks if ranks is None else ranks
        cmd = ([self.binary] if ranks == 1 else self.mpiexec + ["-n", str(ranks), self.binary])
        cmd += [str(w) for w in words]
        # Its own session: a hung run is killed with every process it started (the ranks too).
        child = subprocess.Popen(cmd, env=dict(os.environ, **MPI_ENV), cwd=self.scratch,
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                 start_new_session=True)
        try:
            out, err = child.communicate(timeout=timeout)
            status = child.returncode
        except subprocess.TimeoutExpired:
            os.killpg(child.pid, signal.SIGKILL)
            out, err = child.communicate()
            status = None
        proc = subprocess.CompletedProcess(cmd, status, out, err)
        proc.cmd = " ".join(cmd)
        return proc

    def fresh(self, name):
        out = os.path.join(self.scratch, name)
        shutil.rmtree(out, ignore_errors=True)
        return out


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
                     "--set", "time.max_steps=5", ranks=1, timeout=20)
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


def folder_state(folder):
    """Every file's name, size and modification time: what 'untouched' compares."""
    state = {}
    for name in sorted(os.listdir(folder)):
        st = os.stat(os.path.join(folder, name))
        state[name] = (st.st_size, st.st_mtime_ns)
    return state


def h5py_python():
    """An interpreter that imports h5py (this one, or the system's), or None."""
    for exe in (sys.executable, "/usr/bin/python3"):
        if exe and subprocess.run([exe, "-c", "import h5py, numpy"],
                                  capture_output=True).returncode == 0:
            return exe
    return None


# Damages, by name: a small program run by an interpreter with h5py on the file argv[1].
DAMAGES = {
    "ff_block": None,  # 4 KiB of 0xff in the middle of the file (no h5py needed)
    "flipped_bytes": """
import h5py, sys
with h5py.File(sys.argv[1], "r") as f:
    offset = f["fluid/velocity"].id.get_offset()
with open(sys.argv[1], "r+b") as f:
    f.seek(offset + 8 * 5 + 2)
    byte = f.read(1)[0]
    f.seek(offset + 8 * 5 + 2)
    f.write(bytes([byte ^ 0x24]))
""",
    "nan_position_at_build": """
import h5py, sys
with h5py.File(sys.argv[1], "r+") as f:
    d = f["fluid/position_at_build"]; d[3, 1] = float("nan")
""",
    "negative_mass": """
import h5py, sys
with h5py.File(sys.argv[1], "r+") as f:
    d = f["fluid/mass"]; d[2] = -d[2]
""",
    "duplicate_ids": """
import h5py, sys
with h5py.File(sys.argv[1], "r+") as f:
    d = f["fluid/id"]; d[1] = d[0]
""",
    "negative_mass_no_checksums": """
import h5py, sys
with h5py.File(sys.argv[1], "r+") as f:
    d = f["fluid/mass"]; d[2] = -d[2]
    del f.attrs["checkpoint.digests"]
""",
}
DAMAGE_MESSAGES = {"negative_mass_no_checksums": "not positive"}


def check_damaged_checkpoints(c):
    base = c.fresh("damage_base")
    proc = c.run(c.case, "--quiet", "--output", base, "--set", "output.checkpoint_interval=0.004",
                 ranks=1)
    checkpoints = sorted(f for f in os.listdir(base) if f.startswith("checkpoint_")) \
        if os.path.isdir(base) else []
    if proc.returncode != 0 or len(checkpoints) != 2:
        c.record("damaged_setup", [f"expected two checkpoints, found {checkpoints}"], proc)
        return
    python = h5py_python()
    for name, program in DAMAGES.items():
        if program is not None and python is None:
            print(f"skip  damaged_{name} (no Python with h5py)")
            continue
        folder = c.fresh("damaged_" + name)
        shutil.copytree(base, folder)
        target = os.path.join(folder, checkpoints[1])
        problems = []
        if program is None:
            size = os.path.getsize(target)
            with open(target, "r+b") as f:
                f.seek(size // 2)
                f.write(b"\xff" * 4096)
        else:
            done = subprocess.run([python, "-c", program, target], capture_output=True, text=True)
            if done.returncode != 0:
                c.record("damaged_" + name, ["damaging failed: " + done.stderr])
                continue
        before = folder_state(folder)
        proc = c.run("--restart", target, "--quiet", timeout=30)
        refused(proc, EXIT_BAD_INPUT, DAMAGE_MESSAGES.get(name, f"--restart {target}"), problems)
        if folder_state(folder) != before:
            problems.append("the folder changed")
        c.record("damaged_" + name, problems, proc)
    # The checkpoint before the damaged one still restarts (in the last damaged folder).
    proc = c.run("--restart", os.path.join(folder, checkpoints[0]), "--quiet", timeout=60)
    problems = [] if proc.returncode == 0 else [f"exit status {proc.returncode}, expected 0"]
    c.record("damaged_previous_checkpoint_restarts", problems, proc)


def marker_identity(folder):
    ident = {}
    with open(os.path.join(folder, ".hybridsph-run"), encoding="utf-8") as f:
        for line in f:
            key, _, value = line.strip().partition(": ")
            if key in ("run", "case"):
                ident[key] = value
    return ident


def check_foreign_checkpoint(c):
    a, b = c.fresh("run_a"), c.fresh("run_b")
    proc_a = c.run(c.case, "--quiet", "--output", a, "--set", "output.interval=0.001",
                   "--set", "output.checkpoint_interval=0.004", ranks=1)
    proc_b = c.run(c.case, "--quiet", "--output", b, "--set", "resolution.dx=0.04",
                   "--set", "output.checkpoint_interval=0.004", ranks=1)
    problems = []
    if proc_a.returncode != 0 or proc_b.returncode != 0:
        c.record("foreign_checkpoint", [f"runs A, B: exit {proc_a.returncode}, "
                                        f"{proc_b.returncode}: {proc_a.stderr}{proc_b.stderr}"])
        return
    ida, idb = marker_identity(a), marker_identity(b)
    if len(ida.get("run", "")) != 16 or ida.get("run") == idb.get("run") or \
            ida.get("case") == idb.get("case"):
        problems.append(f"markers' identities: A {ida}, B {idb}")
    copied = os.path.join(a, "checkpoint_00007.h5")
    shutil.copy(os.path.join(b, "checkpoint_00001.h5"), copied)
    before = folder_state(a)
    proc = c.run("--restart", copied, "--quiet", timeout=30)
    refused(proc, EXIT_BAD_INPUT, "belongs to run " + idb.get("run", "?"), problems)
    if folder_state(a) != before:
        problems.append("run A's folder changed")
    c.record("foreign_checkpoint", problems, proc)


def check_folder_race(c):
    out = c.fresh("race")
    cmd = [c.binary, c.case, "--quiet", "--output", out, "--set", "output.interval=0.001"]
    env = dict(os.environ, **MPI_ENV)
    procs = [subprocess.Popen(cmd + ["--set", f"resolution.dx={dx}"], env=env, cwd=c.scratch,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for dx in ("0.05", "0.0495")]
    results = []
    for p in procs:
        try:
            results.append((p.returncode if p.wait(timeout=60) is not None else None,
                            p.communicate()[1]))
        except subprocess.TimeoutExpired:
            p.kill()
            results.append((None, "hung"))
    problems = []
    statuses = sorted(r[0] for r in results if r[0] is not None)
    if statuses != [0, EXIT_BAD_INPUT]:
        problems.append(f"exit statuses {[r[0] for r in results]}, expected one 0 and one 2")
    else:
        loser = next(r[1] for r in results if r[0] == EXIT_BAD_INPUT)
        if loser.count("error: ") != 1 or f"--output {out}" not in loser:
            problems.append(f"the refused run's message: {loser!r}")
        # Every snapshot the winner's: the series lists each once, with one particle count.
        with open(os.path.join(out, "series.xmf"), encoding="utf-8") as f:
            series = f.read()
        counts = set(re.findall(r'NumberOfElements="(\d+)"', series))
        snapshots = [f for f in os.listdir(out) if f.startswith("snapshot_") and f.endswith(".h5")]
        if len(counts) != 1 or len(snapshots) != 11:
            problems.append(f"series.xmf element counts {counts}, snapshots {len(snapshots)}")
    c.record("folder_race", problems)
    for p in procs:
        p.stdout.close()
        p.stderr.close()


def check_restart_read_only(c):
    mnt = os.path.join(c.scratch, "ro")
    os.makedirs(mnt, exist_ok=True)
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=8m", "tmpfs", mnt],
                             capture_output=True, text=True)
    if mounted.returncode != 0:
        print(f"skip  restart_read_only (cannot mount a tmpfs: {mounted.stderr.strip()})")
        return
    try:
        out = os.path.join(mnt, "run")
        proc = c.run(c.case, "--quiet", "--output", out, "--set",
                     "output.checkpoint_interval=0.004", ranks=1)
        problems = []
        if proc.returncode != 0:
            c.record("restart_read_only", ["setup run failed"], proc)
            return
        before = folder_state(out)
        os.makedirs(os.path.join(mnt, "fresh"))  # an empty folder a fresh run cannot write
        remount = subprocess.run(["mount", "-o", "remount,ro", mnt], capture_output=True,
                                 text=True)
        if remount.returncode != 0:
            print(f"skip  restart_read_only (cannot remount read-only: {remount.stderr.strip()})")
            return
        proc = c.run("--restart", os.path.join(out, "checkpoint_00000.h5"), "--quiet",
                     timeout=30)
        refused(proc, EXIT_BAD_INPUT, "cannot be written", problems)
        if "HDF5" in proc.stderr:
            problems.append("HDF5 diagnostics on stderr")
        if folder_state(out) != before:
            problems.append("the folder changed")
        c.record("restart_read_only", problems, proc)
        proc = c.run(c.case, "--quiet", "--output", os.path.join(mnt, "fresh"), ranks=1)
        problems = []
        refused(proc, EXIT_BAD_INPUT, "Read-only file system", problems)
        if "(Success)" in proc.stderr:
            problems.append("the reason given is 'Success'")
        c.record("fresh_read_only_reason", problems, proc)
    finally:
        subprocess.run(["umount", "-l", mnt], capture_output=True)


def check_paths(c):
    out = c.fresh("restart_dir")
    os.makedirs(out)
    proc = c.run("--restart", out, ranks=1, timeout=30)
    problems = []
    refused(proc, EXIT_BAD_INPUT, "a folder, not a checkpoint", problems)
    c.record("restart_folder_path", problems, proc)

    out = c.fresh("dev_zero")
    proc = c.run("/dev/zero", "--quiet", "--output", out, ranks=1, timeout=20)
    problems = []
    refused(proc, EXIT_BAD_INPUT, "not a regular file", problems)
    if os.path.exists(out):
        problems.append(f"{out} was created")
    c.record("case_not_regular", problems, proc)

    big = os.path.join(c.scratch, "big.yaml")
    with open(c.case, encoding="utf-8") as f:
        text = f.read()
    with open(big, "w", encoding="utf-8") as f:
        f.write(text + "#" * (17 << 20) + "\n")
    proc = c.run(big, "--validate", ranks=1, timeout=20)
    problems = []
    refused(proc, EXIT_BAD_INPUT, "MiB a case file may hold", problems)
    c.record("case_too_large", problems, proc)
    os.remove(big)


def check_messages(c):
    plain = os.path.join(c.scratch, "plain.yaml")
    with open(c.case, encoding="utf-8") as f:
        text = f.read()
    with open(plain, "w", encoding="utf-8") as f:
        f.write(text.replace("method:\n  type: hybrid\n  eps: 0.6\n", "method: {type: wcsph}\n"))
    proc = c.run(plain, "--validate", "--set", "fluid[0].initial=hydrostatic", "--set",
                 "fluid[0].pressure=5", ranks=1, timeout=20)
    problems = []
    refused(proc, EXIT_BAD_INPUT, "as well as initial: hydrostatic (--set fluid[0].initial)",
            problems)
    if "line -1" in proc.stderr:
        problems.append("'line -1' in the message")
    c.record("message_hydrostatic_set", problems, proc)

    out = c.fresh("layers")
    proc = c.run(c.case, "--quiet", "--output", out, "--set", "resolution.dx=0.25",
                 ranks=5, timeout=60)
    problems = []
    refused(proc, EXIT_BAD_INPUT, "cell layers", problems)
    if "Usage" in proc.stderr or "--help" in proc.stderr:
        problems.append("the usage text follows the message")
    c.record("message_layers_no_usage", problems, proc)

    for value, ok in (("0", False), ("2", True), ("1e-3", True), ("2.5", False)):
        proc = c.run(c.case, "--validate", "--set", f"walls.repulsion_range={value}", ranks=1,
                     timeout=20)
        problems = []
        if ok and proc.returncode != 0:
            problems.append(f"exit status {proc.returncode}, expected 0")
        if not ok:
            refused(proc, EXIT_BAD_INPUT, "expected a number in (0, 2]", problems)
        c.record(f"repulsion_range_{value}", problems, proc)

    proc = c.run(c.case, "--quiet", "--output", "", ranks=1, timeout=20)
    problems = []
    refused(proc, EXIT_BAD_INPUT, "--output needs a folder", problems)
    if os.path.exists(os.path.join(c.scratch, "out")):
        problems.append("out/ was created")
    c.record("output_empty", problems, proc)


def check_memory(c):
    big = ["--set", "domain.hi=[1000,1000]", "--set", "walls.sides=[]", "--max-memory", "1"]
    proc = c.run(c.case, "--validate", *big, ranks=1, timeout=20)
    problems = []
    refused(proc, EXIT_BAD_INPUT, "cells", problems)
    c.record("memory_grid_validate", problems, proc)
    out = c.fresh("memory_grid")
    proc = c.run(c.case, "--quiet", "--output", out, *big, ranks=1, timeout=20)
    problems = []
    refused(proc, EXIT_BAD_INPUT, "cells", problems)
    if os.path.exists(out):
        problems.append(f"{out} was created")
    c.record("memory_grid_run", problems, proc)
    out = c.fresh("memory_peak")
    proc = c.run(c.case, "--quiet", "--output", out, "--max-memory", "0.01", timeout=30)
    problems = []
    refused(proc, 5, "above --max-memory", problems)
    checkpoints = [f for f in os.listdir(out) if f.startswith("checkpoint_")] \
        if os.path.isdir(out) else []
    if len(checkpoints) != 1:
        problems.append(f"expected one checkpoint, found {checkpoints}")
    try:
        with open(os.path.join(out, "summary.json"), encoding="utf-8") as f:
            status = json.load(f).get("status")
    except (OSError, ValueError) as e:
        status = str(e)
    if status != "memory":
        problems.append(f"summary.json status {status!r}, expected 'memory'")
    c.record("memory_peak_enforced", problems, proc)
    for support in ("1e4", "1e6"):
        proc = c.run(c.case, "--validate", "--set", f"kernel.support={support}", ranks=1,
                     timeout=20)
        problems = []
        refused(proc, EXIT_BAD_INPUT, "kernel.support", problems)
        c.record(f"memory_support_{support}", problems, proc)


def check_long_step_sigterm(c):
    version = subprocess.run(c.mpiexec[:1] + ["--version"], capture_output=True, text=True)
    if not any(word in version.stdout + version.stderr for word in ("Open MPI", "OpenRTE")):
        print("skip  long_step_sigterm (not Open MPI's mpirun)")
        return
    case = os.path.join(c.scratch, "long_step.yaml")
    with open(c.case, encoding="utf-8") as f:
        text = f.read()
    with open(case, "w", encoding="utf-8") as f:
        f.write(text.replace("method:\n  type: hybrid\n  eps: 0.6\n",
                             "method: {type: pcisph, min_iterations: 8000, max_iterations: 8000}\n"))
    out = c.fresh("long_step")
    cmd = c.mpiexec + ["--mca", "odls_base_sigkill_timeout", "8", "-n", "2", c.binary, case,
                       "--quiet", "--output", out, "--set", "resolution.dx=0.008",
                       "--set", "time.end=100"]
    proc = subprocess.Popen(cmd, env=dict(os.environ, **MPI_ENV), cwd=c.scratch,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    problems = []
    deadline = time.time() + 60
    while not os.path.exists(os.path.join(out, "snapshot_00000.h5")) and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)  # into the next step
    proc.send_signal(signal.SIGTERM)
    try:
        _, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        proc.kill()
        _, err = proc.communicate()
        problems.append("hung after SIGTERM")
    checkpoints = [f for f in os.listdir(out) if f.startswith("checkpoint_")] \
        if os.path.isdir(out) else []
    try:
        with open(os.path.join(out, "summary.json"), encoding="utf-8") as f:
            summary = json.load(f)
    except (OSError, ValueError):
        summary = {}
    if len(checkpoints) != 1 or summary.get("status") != "interrupted":
        problems.append(f"checkpoints {checkpoints}, summary status {summary.get('status')!r}: "
                        f"expected one checkpoint and 'interrupted'; stderr {err[-400:]!r}")
    elif summary.get("steps"):
        # Informational: the step is what makes the default 2 s too short.
        print(f"      {summary['wall_seconds'] / (summary['steps'] + 1):.1f} s per step")
    c.record("long_step_sigterm", problems)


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
        check_damaged_checkpoints(c)
        check_foreign_checkpoint(c)
        check_folder_race(c)
        check_restart_read_only(c)
        check_paths(c)
        check_messages(c)
        check_memory(c)
        check_long_step_sigterm(c)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return c.summary()


if __name__ == "__main__":
    sys.exit(main())
