#!/usr/bin/env python3
"""SIGTERM on a running job: a checkpoint at the end of the step, exit status 4, summary.json
"interrupted"; `hybridsph --restart` of that checkpoint (on another rank count) continues in the
same folder until SIGUSR1 through mpiexec (exit 4), and series.xmf lists every snapshot once. The
restarted job's progress rate and ETA, and its summary's rate, count its own steps only. A file
that is not a checkpoint is refused with exit 2 and one message.

SIGTERM sent to mpiexec (Open MPI's mpirun exits 1 whatever the ranks return): summary.json
says "interrupted" and names the checkpoint, the status scripts/slurm_job.sh resubmits on; that
script, run with a stand-in for srun that sends SIGTERM to mpiexec and one for sbatch, restarts
from the newest checkpoint, resubmits itself with SUBMITS + 1, and stops at MAX_RESUBMITS.

Usage: check_restart.py --binary PATH --case CASE.yaml --ranks N [--slurm-script PATH]
                        -- MPIEXEC [ARGS...]
Standard library only (the bitwise comparison of the restarted run is tests/mpi/test_restart).
"""

import argparse
import json
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time


PROGRESS = re.compile(r"^  step +(\d+)  t (\S+) / (\S+) s  dt \S+  ETA +(\S+) s  (\S+) "
                      r"particle-steps/s$")


def read_summary(folder):
    with open(os.path.join(folder, "summary.json")) as f:
        return json.load(f)


def wait_for(path, seconds):
    deadline = time.time() + seconds
    while time.time() < deadline and not os.path.exists(path):
        time.sleep(0.05)


def stop(proc, sig, failures, what, timeout=120):
    """Sends `sig` to `proc` and waits for it; returns (stdout, stderr)."""
    proc.send_signal(sig)
    try:
        return proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        failures.append(f"{what}: did not stop within {timeout} s")
        return proc.communicate()


def check_restart_rates(line, arrival, summary, stdout, failures):
    """The restarted job's first progress line and its summary count the steps it took, from
    the checkpoint's step and time (summary restarted_from), against its own wall time."""
    start = summary.get("restarted_from")
    if not start:
        failures.append(f"restart: summary.json has no restarted_from: {summary}")
        return
    s0, t0 = start["step"], start["time"]
    particles = summary["particles"]["fluid"] + summary["particles"]["wall"]
    m = PROGRESS.match(line or "")
    if not m:
        failures.append(f"restart: no progress line (got {line!r})")
        return
    step, t, t_end, eta, rate = (int(m.group(1)), float(m.group(2)), float(m.group(3)),
                                 float(m.group(4)), float(m.group(5)))
    # The wall time the line's rate implies; the first line comes after 1 s of this job (and
    # before the test read it). Counting every step since t = 0 would imply less when the
    # checkpoint's steps are a good share of the step count (here about 2/3).
    elapsed = particles * (step - s0) / rate
    if not 0.95 <= elapsed <= arrival + 0.5:
        failures.append(f"restart: progress {line!r} implies {elapsed:.3g} s of this job's wall "
                        f"time, expected 1 to {arrival:.3g} s (checkpoint at step {s0})")
    expected_eta = elapsed * (t_end - t) / (t - t0)
    if abs(eta - expected_eta) > 0.02 * expected_eta + 0.1:
        failures.append(f"restart: ETA {eta} s, expected {expected_eta:.4g} s from this job's "
                        f"simulated time since t = {t0}")
    steps = summary["steps"] - s0
    if abs(summary["particle_steps_per_second"] * summary["wall_seconds"] -
           particles * steps) > 1e-6 * particles * steps:
        failures.append(f"restart: summary particle_steps_per_second "
                        f"{summary['particle_steps_per_second']} is not {steps} steps of this "
                        f"job over {summary['wall_seconds']} s")
    if f"({steps} of them in this job, from t = " not in stdout:
        failures.append(f"restart: the end-of-run summary does not count this job's {steps} steps")


def check_signals(args, scratch, failures):
    out = os.path.join(scratch, "run")
    # A long run, signalled a while after its first snapshot (so that the restart below starts
    # at a good share of the steps it reaches within its first progress line).
    proc = subprocess.Popen([args.binary, args.case, "--output", out, "--quiet",
                             "--set", "time.end=100"], cwd=scratch,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for(os.path.join(out, "snapshot_00001.h5"), 60)
    time.sleep(2)
    stdout, stderr = stop(proc, signal.SIGTERM, failures, "SIGTERM", timeout=60)
    checkpoints = sorted(f for f in os.listdir(out) if f.startswith("checkpoint_"))
    if proc.returncode != 4:
        failures.append(f"SIGTERM: exit status {proc.returncode}, expected 4; stderr {stderr!r}")
    if "SIGTERM at step" not in stderr or "hybridsph --restart" not in stderr:
        failures.append(f"SIGTERM: no message naming the signal and the restart: {stderr!r}")
    if len(checkpoints) != 1:
        failures.append(f"SIGTERM: expected one checkpoint, found {checkpoints}")
        return out
    summary = read_summary(out)
    if summary.get("status") != "interrupted":
        failures.append(f"summary.json status {summary.get('status')!r}, expected interrupted")
    # Restart on another rank count, to a nearer end: --restart takes no --set, so the case's
    # time.end=100 stays; the restarted run is stopped by SIGUSR1 after its first progress line.
    checkpoint = os.path.join(out, checkpoints[0])
    launched = time.time()
    restart = subprocess.Popen([*args.mpiexec, "-n", str(args.ranks), args.binary,
                                "--restart", checkpoint], cwd=scratch,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    first_progress, arrival = None, 0.0
    for line in restart.stdout:
        if line.startswith("  step "):
            first_progress, arrival = line.rstrip("\n"), time.time() - launched
            break
    out2, err2 = stop(restart, signal.SIGUSR1, failures, "restart + SIGUSR1")
    if restart.returncode != 4 or "SIGUSR1 at step" not in err2:
        failures.append(f"restart + SIGUSR1: exit status {restart.returncode}, expected 4; "
                        f"stderr {err2!r}")
    summary = read_summary(out)
    if summary.get("status") != "interrupted" or summary.get("ranks") != args.ranks:
        failures.append(f"restart: summary.json {summary.get('status')!r} on "
                        f"{summary.get('ranks')} ranks")
    check_restart_rates(first_progress, arrival, summary, out2, failures)
    later = sorted(f for f in os.listdir(out) if f.startswith("checkpoint_"))
    if len(later) != 2 or later[0] != checkpoints[0]:
        failures.append(f"restart: checkpoints {later}, expected {checkpoints[0]} and one more")
    with open(os.path.join(out, "series.xmf")) as f:
        series = f.read()
    snapshots = sorted(f for f in os.listdir(out)
                       if f.startswith("snapshot_") and f.endswith(".h5"))
    for name in snapshots:
        if series.count(f"{name}:") == 0 or series.count(f'"{name[:-3]}"') > 1:
            failures.append(f"series.xmf does not list {name} exactly once")
            break
    return out


def check_mpiexec_sigterm(args, scratch, failures):
    """SIGTERM to mpiexec: whatever its exit status, the run checkpoints and its summary says
    "interrupted" and names the checkpoint."""
    out = os.path.join(scratch, "mpiexec_term")
    proc = subprocess.Popen([*args.mpiexec, "-n", str(args.ranks), args.binary, args.case,
                             "--output", out, "--quiet", "--set", "time.end=100"], cwd=scratch,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for(os.path.join(out, "snapshot_00001.h5"), 60)
    _, stderr = stop(proc, signal.SIGTERM, failures, "mpiexec + SIGTERM")
    print(f"info  SIGTERM to {os.path.basename(args.mpiexec[0])}: exit status {proc.returncode}")
    if proc.returncode not in (1, 4):
        failures.append(f"mpiexec + SIGTERM: exit status {proc.returncode}, expected 4 (or 1, "
                        f"Open MPI's mpirun); stderr {stderr!r}")
    checkpoints = sorted(f for f in os.listdir(out) if f.startswith("checkpoint_")) \
        if os.path.isdir(out) else []
    try:
        summary = read_summary(out)
    except OSError:
        summary = {}
    if summary.get("status") != "interrupted" or len(checkpoints) != 1 or \
            checkpoints[0] not in summary.get("status_reason", ""):
        failures.append(f"mpiexec + SIGTERM: summary.json status {summary.get('status')!r} "
                        f"({summary.get('status_reason')!r}), checkpoints {checkpoints}; "
                        f"expected interrupted, naming its one checkpoint; stderr {stderr!r}")


FAKE_SRUN = """#!/bin/bash
# srun for the test: the command under mpiexec, which gets SIGTERM after FAKE_SRUN_TERM seconds.
{mpiexec} -n {ranks} "$@" & pid=$!
sleep "$FAKE_SRUN_TERM"
kill -TERM $pid
wait $pid
"""
FAKE_SBATCH = """#!/bin/bash
# sbatch for the test: records what would be submitted.
echo "SUBMITS=$SUBMITS $*" >> {record}
"""


def check_slurm_chain(args, scratch, failures):
    """scripts/slurm_job.sh resubmits on summary.json's "interrupted", not on mpiexec's status."""
    folder = os.path.join(scratch, "slurm")
    os.makedirs(folder)
    out, record = os.path.join(folder, "run"), os.path.join(folder, "submitted")
    with open(args.case) as f:
        text = f.read()
    case = os.path.join(folder, "long.yaml")
    with open(case, "w") as f:  # the job script takes no --set: a case that runs long
        f.write(re.sub(r"time: \{end: [^,}]+", "time: {end: 100", text, count=1))
    tools = {"srun": FAKE_SRUN.format(mpiexec=shlex.join(args.mpiexec), ranks=args.ranks),
             "sbatch": FAKE_SBATCH.format(record=shlex.quote(record))}
    for name, body in tools.items():
        with open(os.path.join(folder, name), "w") as f:
            f.write(body)
        os.chmod(os.path.join(folder, name), 0o755)
    env = dict(os.environ, SRUN=os.path.join(folder, "srun"),
               SBATCH=os.path.join(folder, "sbatch"), HYBRIDSPH=args.binary,
               SLURM_SUBMIT_DIR=folder, SLURM_JOB_ID="1", SLURM_JOB_NAME="hybridsph",
               FAKE_SRUN_TERM="3", MAX_RESUBMITS="2")

    def job(submits):
        proc = subprocess.run(["bash", args.slurm_script, case, out], cwd=folder,
                              env=dict(env, SUBMITS=str(submits)), capture_output=True,
                              text=True, timeout=120)
        submitted = open(record).read().splitlines() if os.path.exists(record) else []
        return proc, submitted

    proc, submitted = job(0)
    if "starting" not in proc.stdout or "resubmitting" not in proc.stdout or \
            submitted != [f"SUBMITS=1 --export=ALL --job-name=hybridsph "
                          f"{folder}/scripts/slurm_job.sh {case} {out}"]:
        failures.append(f"slurm_job.sh, first job: status {proc.returncode}, stdout "
                        f"{proc.stdout!r}, stderr {proc.stderr!r}, submitted {submitted}")
        return
    proc, submitted = job(1)
    if "restarting from " + os.path.join(out, "checkpoint_00000.h5") not in proc.stdout or \
            len(submitted) != 2 or not submitted[1].startswith("SUBMITS=2 "):
        failures.append(f"slurm_job.sh, second job: status {proc.returncode}, stdout "
                        f"{proc.stdout!r}, stderr {proc.stderr!r}, submitted {submitted}")
        return
    proc, submitted = job(2)
    if proc.returncode != 4 or "2 resubmissions already: stopping" not in proc.stderr or \
            len(submitted) != 2:
        failures.append(f"slurm_job.sh at MAX_RESUBMITS: status {proc.returncode} (expected 4), "
                        f"stderr {proc.stderr!r}, submitted {submitted}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--binary", required=True)
    parser.add_argument("--case", required=True)
    parser.add_argument("--ranks", type=int, default=2)
    parser.add_argument("--slurm-script", help="scripts/slurm_job.sh (skipped without it)")
    parser.add_argument("mpiexec", nargs="+")
    args = parser.parse_args()
    args.binary, args.case = os.path.abspath(args.binary), os.path.abspath(args.case)
    if args.slurm_script:
        args.slurm_script = os.path.abspath(args.slurm_script)
    scratch = tempfile.mkdtemp(prefix="hybridsph_restart_")
    failures = []

    out = check_signals(args, scratch, failures)
    check_mpiexec_sigterm(args, scratch, failures)
    if args.slurm_script:
        check_slurm_chain(args, scratch, failures)

    # Not a checkpoint: refused.
    snapshot = os.path.join(out, "snapshot_00000.h5")
    status = subprocess.run([args.binary, "--restart", snapshot], cwd=scratch,
                            capture_output=True, text=True, timeout=60)
    if status.returncode != 2 or "not a hybridsph checkpoint" not in status.stderr or \
            len(status.stderr.strip().splitlines()) != 1:
        failures.append(f"--restart of a snapshot: status {status.returncode}, stderr "
                        f"{status.stderr!r}")

    shutil.rmtree(scratch, ignore_errors=True)
    for f in failures:
        print("FAIL  " + f)
    print(f"{'ok' if not failures else f'{len(failures)} failures'}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
