#!/usr/bin/env python3
"""The command line of the hybridsph binary: messages, exit statuses and the --help text.

Every mistake on the command line exits with status 2 and prints, on stderr, one line
"error: MESSAGE" followed by the usage text (the same text --help prints on stdout, exit 0).
The first mistake in command-line order is the one reported. MESSAGE is one of:
  no case file given / unknown option 'X' / more than one case file ('A', 'B') /
  --output needs a value / --set needs a value / --set 'X': expected key.path=value

The --help text names every option src/main.cpp registers with CLI11, in its synopsis and in
its list, and no other; --version names the commit of the source tree (git describe, when it is
a git checkout) and the build's flavour.

Usage: check_command_line.py --binary PATH --case GOOD.yaml --source-dir DIR [--native ON|OFF].
Runs the binary as a singleton MPI job in an empty scratch directory (nothing may be written
there). Standard library only.
"""

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile

ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}


def registered_options(main_cpp):
    """The option names CLI11 is given in main.cpp: add_option("-o,--output", ...) -> -o, --output."""
    with open(main_cpp, encoding="utf-8") as f:
        source = f.read()
    names = set()
    for spec in re.findall(r'add_(?:option|flag)\(\s*"([^"]+)"', source):
        names.update(spec.split(","))
    return names


def help_options(usage):
    """The option names of the --help text: those of its synopsis (up to the first empty line)
    and those its list describes (lines "  --name ..." or "  -x, --name ...")."""
    synopsis, _, rest = usage.partition("\n\n")
    in_synopsis = set(re.findall(r"(?<![\w-])(--?[a-z][a-z-]*)", synopsis))
    described = set()
    for line in rest.splitlines():
        m = re.match(r"  (-[a-z], )?(--[a-z][a-z-]*)", line)
        if m:
            described.add(m.group(2))
            if m.group(1):
                described.add(m.group(1)[:2])
    return in_synopsis, described


def check_options_documented(usage, main_cpp, failures):
    registered = registered_options(main_cpp)
    if not registered:
        failures.append(f"no add_option/add_flag found in {main_cpp}")
        return
    in_synopsis, described = help_options(usage)
    for name in sorted(registered):
        if name.startswith("--") and name not in in_synopsis:
            failures.append(f"the --help synopsis lacks {name}")
        if name not in described:
            failures.append(f"the --help list does not describe {name}")
    for name in sorted((in_synopsis | described) - registered):
        failures.append(f"--help names {name}, which main.cpp does not register")


def check_version(out, source_dir, native, failures):
    """One line: the version, the commit (that of HEAD when the source is a git checkout) and
    the flavour (native or portable, as the build was configured)."""
    m = re.fullmatch(r"hybridsph (\S+), commit (\S+), build (.+)\n", out)
    if not m:
        failures.append(f"--version: {out!r} is not 'hybridsph VERSION, commit C, build FLAVOUR'")
        return
    commit, flavour = m.group(2), m.group(3)
    try:
        head = subprocess.run(["git", "-C", source_dir, "rev-parse", "HEAD"], capture_output=True,
                              text=True, timeout=30)
    except OSError:
        head = None
    if head is not None and head.returncode == 0:
        short = re.search(r"(?:^|-g)([0-9a-f]{7,40})(?:-dirty)?$", commit)
        if not short or not head.stdout.strip().startswith(short.group(1)):
            # Others may commit to the tree between the build and this test: a commit whose
            # successors change no source (src, include, CMakeLists.txt) built the same binary.
            same = short and subprocess.run(
                ["git", "-C", source_dir, "diff", "--quiet", short.group(1), "HEAD", "--",
                 "src", "include", "CMakeLists.txt"], capture_output=True, timeout=30)
            if not same or same.returncode != 0:
                failures.append(f"--version: commit {commit!r} is not HEAD "
                                f"{head.stdout.strip()} (rebuild after a commit?)")
    elif commit != "unknown":
        failures.append(f"--version: commit {commit!r} outside a git checkout, expected unknown")
    word = {"ON": "native", "OFF": "portable"}.get(native.upper())
    if not flavour.startswith(("native", "portable")) or (word and not flavour.startswith(word)):
        failures.append(f"--version: flavour {flavour!r}, expected it to start with {word}")
    if "pair cache float" not in flavour and "pair cache double" not in flavour:
        failures.append(f"--version: flavour {flavour!r} does not name the pair cache's type")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--binary", required=True)
    parser.add_argument("--case", required=True, help="a valid case file")
    parser.add_argument("--source-dir", required=True, help="the source tree (src/main.cpp)")
    parser.add_argument("--native", default="", help="HYBRIDSPH_NATIVE of the build (ON/OFF)")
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
    check_options_documented(usage, os.path.join(args.source_dir, "src", "main.cpp"), failures)
    for option in ("-o, --output DIR", "--set key=value", "--max-memory GB", "--skin FRACTION",
                   "--checkpoint-every-wall SECONDS\n", "--restart FILE",
                   "--list-reuse relative|verlet\n", "-h, --help"):
        if f"\n  {option}" + ("" if option.endswith("\n") else " ") not in usage:
            failures.append(f"--help does not describe {option} with its value")
    if ("Exit status: 0 success, 1 run-time failure, 2 bad command line, case file or output\n"
            "folder, 3 the watchdog stopped the run (it diverged, or fluid left the domain under\n"
            "escape: stop" not in usage or
            "4 stopped\nby SIGTERM or SIGUSR1 after writing a checkpoint" not in usage):
        failures.append("--help does not give the exit statuses")
    if run("-h")[1] != usage:
        failures.append("-h differs from --help")
    status, out, err = run("--version")
    if status != 0 or err:
        failures.append(f"--version: status {status}, stderr {err!r}")
    check_version(out, args.source_dir, args.native, failures)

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
        (["--restart", "x.h5", "--skin", "0.3"],
         "--restart keeps the checkpoint's neighbour lists: no --skin or --list-reuse"),
        (["--restart", "x.h5", "--list-reuse", "verlet"],
         "--restart keeps the checkpoint's neighbour lists: no --skin or --list-reuse"),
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
