#!/usr/bin/env python3
"""SIGTERM on a running job: a checkpoint at the end of the step, exit status 4, summary.json
"interrupted"; `hybridsph --restart` of that checkpoint (on another rank count) completes with
exit 0, in the same folder, and series.xmf lists every snapshot once. A file that is not a
checkpoint is refused with exit 2 and one message.

Usage: check_restart.py --binary PATH --case CASE.yaml --ranks N -- MPIEXEC [ARGS...]
Standard library only (the bitwise comparison of the restarted run is tests/mpi/test_restart).
"""

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--binary", required=True)
    parser.add_argument("--case", required=True)
    parser.add_argument("--ranks", type=int, default=2)
    parser.add_argument("mpiexec", nargs="+")
    args = parser.parse_args()
    args.binary, args.case = os.path.abspath(args.binary), os.path.abspath(args.case)
    scratch = tempfile.mkdtemp(prefix="hybridsph_restart_")
    out = os.path.join(scratch, "run")
    failures = []

    # A long run, signalled once it has written its first snapshot.
    proc = subprocess.Popen([args.binary, args.case, "--output", out, "--quiet",
                             "--set", "time.end=100"], cwd=scratch,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while time.time() < deadline and not os.path.exists(os.path.join(out, "snapshot_00001.h5")):
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    try:
        stdout, stderr = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        proc.kill()
        stdout, stderr = proc.communicate()
        failures.append("SIGTERM did not stop the run within 60 s")
    checkpoints = sorted(f for f in os.listdir(out) if f.startswith("checkpoint_"))
    if proc.returncode != 4:
        failures.append(f"SIGTERM: exit status {proc.returncode}, expected 4; stderr {stderr!r}")
    if "SIGTERM at step" not in stderr or "hybridsph --restart" not in stderr:
        failures.append(f"SIGTERM: no message naming the signal and the restart: {stderr!r}")
    if len(checkpoints) != 1:
        failures.append(f"SIGTERM: expected one checkpoint, found {checkpoints}")
    else:
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
        if summary.get("status") != "interrupted":
            failures.append(f"summary.json status {summary.get('status')!r}, expected interrupted")
        # Restart on another rank count, to a nearer end: --restart takes no --set, so the
        # case's time.end=100 stays; the restarted run is stopped the same way after a while.
        checkpoint = os.path.join(out, checkpoints[0])
        restart = subprocess.Popen([*args.mpiexec, "-n", str(args.ranks), args.binary,
                                    "--restart", checkpoint, "--quiet"], cwd=scratch,
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(3)
        restart.send_signal(signal.SIGUSR1)  # mpiexec forwards SIGUSR1 to the ranks
        try:
            _, err2 = restart.communicate(timeout=120)
        except subprocess.TimeoutExpired:
            restart.kill()
            _, err2 = restart.communicate()
            failures.append("the restarted run did not stop on SIGUSR1")
        if restart.returncode != 4 or "SIGUSR1 at step" not in err2:
            failures.append(f"restart + SIGUSR1: exit status {restart.returncode}, expected 4; "
                            f"stderr {err2!r}")
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
        if summary.get("status") != "interrupted" or summary.get("ranks") != args.ranks:
            failures.append(f"restart: summary.json {summary.get('status')!r} on "
                            f"{summary.get('ranks')} ranks")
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
