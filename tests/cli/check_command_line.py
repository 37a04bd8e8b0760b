#!/usr/bin/env python3
"""The command line of the hybridsph binary: messages, exit statuses and the --help text.

Every mistake on the command line exits with status 2 and prints, on stderr, one line
"error: MESSAGE" followed by the usage text (the same text --help prints on stdout, exit 0).
The first mistake in command-line order is the one reported. MESSAGE is one of:
  no case file given / unknown option 'X' / more than one case file ('A', 'B') /
  --output needs a value / --set needs a value / --set 'X': expected key.path=value

Usage: check_command_line.py --binary PATH --case GOOD.yaml. Runs the binary as a singleton
MPI job in an empty scratch directory (nothing may be written there). Standard library only.
"""

import argparse
import os
import shutil
import subprocess
import sys
import tempfile

ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--binary", required=True)
    parser.add_argument("--case", required=True, help="a valid case file")
    args = parser.parse_args()
    binary, good = os.path.abspath(args.binary), os.path.abspath(args.case)
    scratch = tempfile.mkdtemp(prefix="hybridsph_cmdline_")

    def run(*argv):
        proc = subprocess.run([binary, *argv], cwd=scratch, env=dict(os.environ, **ENV),
                              capture_output=True, text=True, timeout=60)
        return proc.returncode, proc.stdout, proc.stderr

    failures = []
    status, usage, err = run("--help")
    if status != 0 or err or not usage.startswith("usage: hybridsph CASE.yaml"):
        failures.append(f"--help: status {status}, stdout {usage!r}, stderr {err!r}")
    for option in ("--output DIR", "--set key=value", "--validate", "--overwrite",
                   "--max-memory GB", "--checkpoint-every-wall SECONDS\n", "--restart FILE",
                   "--list-reuse relative|verlet\n",
                   "--quiet", "--version", "--help"):
        if f"\n  {option}" + ("" if option.endswith("\n") else " ") not in usage:
            failures.append(f"--help does not describe {option}")
    if ("Exit status: 0 success, 1 run-time failure, 2 bad command line, case file or output\n"
            "folder, 3 the watchdog stopped the run (it diverged, or fluid left the domain under\n"
            "escape: stop" not in usage or
            "4 stopped\nby SIGTERM or SIGUSR1 after writing a checkpoint" not in usage):
        failures.append("--help does not give the exit statuses")
    if run("-h")[1] != usage:
        failures.append("-h differs from --help")
    status, out, err = run("--version")
    if status != 0 or not out.startswith("hybridsph ") or len(out.splitlines()) != 1:
        failures.append(f"--version: status {status}, stdout {out!r}")

    mistakes = [
        ([], "no case file given"),
        (["--bogus"], "unknown option '--bogus'"),
        ([good, "-x"], "unknown option '-x'"),
        ([good, "--quiet=1"], "unknown option '--quiet=1'"),
        ([good, "-ofoo"], "unknown option '-ofoo'"),  # no glued short options
        ([good, "-hq"], "unknown option '-hq'"),
        ([good, "--set="], "--set '': expected key.path=value"),
        ([good, "--max-memory"], "--max-memory needs a value"),
        ([good, "--max-memory="], "--max-memory '': expected a number of GB > 0"),
        ([good, "--max-memory", "-0.5"], "--max-memory '-0.5': expected a number of GB > 0"),
        ([good, "--max-memory=abc"], "--max-memory 'abc': expected a number of GB > 0"),
        ([good, "--output"], "--output needs a value"),
        ([good, "--set"], "--set needs a value"),
        ([good, "--set", "time.end"], "--set 'time.end': expected key.path=value"),
        ([good, "--set=time.end"], "--set 'time.end': expected key.path=value"),
        ([good, "--set", "time.end=1", "--set", "foo"], "--set 'foo': expected key.path=value"),
        ([good, good], f"more than one case file ('{good}', '{good}')"),
        # the first mistake in command-line order is the one reported
        ([good, good, "--bogus"], f"more than one case file ('{good}', '{good}')"),
        ([good, "--bogus", good], "unknown option '--bogus'"),
        (["--bogus", "--output"], "unknown option '--bogus'"),
        ([good, "--bogus", "--set", "foo"], "unknown option '--bogus'"),
        (["--help", "--bogus"], "unknown option '--bogus'"),
        (["--validate"], "no case file given"),
        ([good, "--checkpoint-every-wall", "0"],
         "--checkpoint-every-wall '0': expected a number of seconds > 0"),
        ([good, "--checkpoint-every-wall"], "--checkpoint-every-wall needs a value"),
        ([good, "--list-reuse"], "--list-reuse needs a value"),
        ([good, "--list-reuse", "fast"], "--list-reuse needs 'relative' or 'verlet', got 'fast'"),
        (["--restart"], "--restart needs a value"),
        (["--restart", "x.h5", good], "--restart takes the case from the checkpoint: no case file"),
        (["--restart", "x.h5", "--set", "time.end=1"],
         "--restart continues the checkpoint's case in its folder: no --set, --output or "
         "--overwrite"),
    ]
    for argv, message in mistakes:
        status, out, err = run(*argv)
        expected = f"error: {message}\n{usage}"
        if status != 2 or out or err != expected:
            failures.append(f"{argv}: status {status} (expected 2), stdout {out!r},\n"
                            f"  stderr {err!r},\n  expected stderr {expected!r}")

    # Good command lines: the option forms that take a value, repeated --set, flags in any order.
    for argv in ([good, "--validate"], ["--validate", good, "--quiet"],
                 [good, "--validate", "--output=x", "--set=time.end=0.5"],
                 [good, "--validate", "-o", "x", "--set", "time.end=0.5", "--set", "time.cfl=0.2"],
                 [good, "--validate", "--list-reuse", "verlet", "--list-reuse=relative"],
                 ["--set", "time.end=0.5", good, "--validate", "--output", "x", "--output", "y"]):
        status, out, err = run(*argv)
        if status != 0 or err or "): valid\n" not in out:
            failures.append(f"{argv}: status {status}, stdout {out!r}, stderr {err!r}")
        elif "--set" in " ".join(argv) and "t = 0.5 s" not in out:
            failures.append(f"{argv}: the --set time.end=0.5 is not in effect: {out!r}")

    left = os.listdir(scratch)
    if left:
        failures.append(f"files were written to the working directory: {left}")
    shutil.rmtree(scratch, ignore_errors=True)
    for f in failures:
        print("FAIL  " + f)
    print(f"{'ok' if not failures else f'{len(failures)} failures'}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
