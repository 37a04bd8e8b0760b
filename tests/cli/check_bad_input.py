#!/usr/bin/env python3
"""Runs the real hybridsph binary on bad input under MPI and checks how it fails.

For every scenario: the exit status is 2, exactly one line starting with "error:" is printed
(on stderr, once for the whole job, not once per rank), that line has the form
"error: LOCATION: KEY: ...; expected ..." with the expected key and location (FILE:LINE or
--set KEY), and nothing is written: neither the --output directory nor any other file appears
in the working directory.

Scenarios:
  * every tests/cli/bad/*.yaml. Its header names what to expect:
        # check-key: fluid[0].desnity      (empty: the message names no key)
        # check-text: did you mean          (optional: a piece of the message)
    and the line that should be reported carries the comment "# <- error".
  * unreadable case files: a missing path, a directory, a file without read permission
    (skipped when running as root, for whom permissions are not enforced);
  * --set overrides of an unknown key and with a bad value, on tests/cli/good.yaml;
  * good.yaml with --validate: exit status 0, nothing written; with an out-of-range hybrid
    parameter the warning is printed exactly once.

Usage: check_bad_input.py --binary PATH [--cases DIR] [--ranks N] [-- MPIEXEC [ARGS...]]
Standard library only.
"""

import argparse
import os
import re
import shutil
import stat
import subprocess
import sys
import tempfile

MPI_ENV = {
    "OMPI_ALLOW_RUN_AS_ROOT": "1",
    "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
    "OMPI_MCA_rmaps_base_oversubscribe": "1",
}
MESSAGE = re.compile(r"^error: (?P<location>.+?): (?P<rest>.*); expected .+$")
TIMEOUT = 120  # seconds per run


class Scenario:
    def __init__(self, name, case, extra=(), key="", location="", text="", status=2,
                 warning=None):
        self.name = name
        self.case = case  # path given to the binary
        self.extra = list(extra)  # further command-line arguments
        self.key = key  # expected key ("" when none)
        self.location = location  # expected location: "FILE:LINE", "FILE" or "--set KEY"
        self.text = text  # expected piece of the message
        self.status = status  # expected exit status
        self.warning = warning  # for status 0: a key the single warning line must name


def scenario_from_file(path):
    """A bad/*.yaml file: expectations from its header, the line from the '# <- error' mark."""
    key, text, line = "", "", None
    with open(path, encoding="utf-8") as f:
        for number, content in enumerate(f, start=1):
            m = re.match(r"#\s*check-(key|text):\s*(.*?)\s*$", content)
            if m and m.group(1) == "key":
                key = m.group(2)
            elif m:
                text = m.group(2)
            if "# <- error" in content:
                line = number
    if line is None:
        raise SystemExit(f"{path}: no line marked '# <- error'")
    name = os.path.splitext(os.path.basename(path))[0]
    return Scenario(name, path, key=key, location=f"{path}:{line}", text=text)


def run(mpiexec, ranks, binary, scenario, workdir):
    """Runs one scenario in `workdir` (empty); returns a list of failure descriptions."""
    output = os.path.join(workdir, "out")
    cmd = mpiexec + ["-n", str(ranks), binary, scenario.case, "--output", output] + scenario.extra
    env = dict(os.environ, **MPI_ENV)
    try:
        proc = subprocess.run(cmd, cwd=workdir, env=env, capture_output=True, text=True,
                              timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        return [f"timed out after {TIMEOUT} s: {' '.join(cmd)}"]
    failures = []
    lines = (proc.stdout + proc.stderr).splitlines()
    errors = [l for l in lines if l.startswith("error:")]
    if proc.returncode != scenario.status:
        failures.append(f"exit status {proc.returncode}, expected {scenario.status}")

    if scenario.status != 0:
        # Count anywhere in the output: lines from two ranks may run together.
        count = (proc.stdout + proc.stderr).count("error: ")
        if count != 1:
            failures.append(f"'error: ' is printed {count} times, expected exactly once")
        if errors:
            msg = errors[0]
            if msg not in proc.stderr.splitlines():
                failures.append("the error message is not on stderr")
            m = MESSAGE.match(msg)
            if not m:
                failures.append("message is not 'error: LOCATION: KEY: ...; expected ...'")
            elif m.group("location") != scenario.location:
                failures.append(f"location '{m.group('location')}', expected "
                                f"'{scenario.location}'")
            if scenario.key and f": {scenario.key}: " not in msg:
                failures.append(f"message does not name the key '{scenario.key}'")
            if scenario.text and scenario.text not in msg:
                failures.append(f"message lacks '{scenario.text}'")
    else:
        if errors:
            failures.append(f"unexpected error output: {errors[0]}")
        if scenario.warning is not None:
            warnings = [l for l in lines if l.startswith("warning:")]
            named = (proc.stdout + proc.stderr).count(f": {scenario.warning}: ")
            if named != 1:
                failures.append(f"{named} warnings name '{scenario.warning}', expected "
                                f"exactly 1 (warnings: {warnings})")

    if os.path.exists(output):
        failures.append(f"the output directory {output} was created")
    left = sorted(os.listdir(workdir))
    if left:
        failures.append(f"files were written to the working directory: {left}")
    if failures:
        failures.append("command: " + " ".join(cmd))
        failures.append("exit status: " + str(proc.returncode))
        failures.append("stdout:\n" + proc.stdout.rstrip())
        failures.append("stderr:\n" + proc.stderr.rstrip())
    return failures


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--binary", required=True, help="the hybridsph executable")
    parser.add_argument("--cases", default=here, help="folder holding good.yaml and bad/")
    parser.add_argument("--ranks", type=int, default=2)
    parser.add_argument("mpiexec", nargs="*", help="MPI launcher and its options (after --)")
    args = parser.parse_args()
    mpiexec = args.mpiexec or ["mpiexec", "--oversubscribe"]
    binary = os.path.abspath(args.binary)
    cases = os.path.abspath(args.cases)
    good = os.path.join(cases, "good.yaml")

    scratch = tempfile.mkdtemp(prefix="hybridsph_cli_")
    try:
        bad_dir = os.path.join(cases, "bad")
        scenarios = [scenario_from_file(os.path.join(bad_dir, f))
                     for f in sorted(os.listdir(bad_dir)) if f.endswith(".yaml")]

        # Unreadable case files, kept outside the working directory of each run.
        files = os.path.join(scratch, "files")
        os.makedirs(files)
        missing = os.path.join(files, "no_such_case.yaml")
        scenarios.append(Scenario("missing_file", missing, location=missing,
                                  text="cannot read the case file"))
        scenarios.append(Scenario("directory", files, location=files, text="is a directory"))
        locked = os.path.join(files, "locked.yaml")
        shutil.copy(good, locked)
        os.chmod(locked, 0)
        skipped = []
        if os.access(locked, os.R_OK):  # root: permissions are not enforced
            skipped.append("no_permission (running as root)")
        else:
            scenarios.append(Scenario("no_permission", locked, location=locked,
                                      text="Permission denied"))

        # --set overrides.
        scenarios.append(Scenario("set_unknown_key", good, ["--set", "time.ned=1"],
                                  key="time.ned", location="--set time.ned",
                                  text="did you mean 'end'?"))
        scenarios.append(Scenario("set_bad_value", good, ["--set", "method.eta=2"],
                                  key="method.eta", location="--set method.eta",
                                  text="expected a number in (0, 1)"))
        scenarios.append(Scenario("set_unknown_section", good, ["--set", "effect.gravity=[0,1]"],
                                  key="effect", location="--set effect.gravity",
                                  text="did you mean 'effects'?"))

        # Input that cannot hurt (issue 9): each defect a hostile user found, refused with
        # its key before anything is allocated or written.
        def refused(name, sets, key, text, location=None):
            extra = []
            for x in sets:
                extra += ["--set", x] if not x.startswith("--") else [x]
            scenarios.append(Scenario(name, good, extra, key=key,
                                      location=location or f"--set {sets[-1].split('=')[0]}",
                                      text=text))
        refused("overlapping_blocks", ["fluid[1]={box: {lo: [0, 0], hi: [0.2, 0.2]}}"],
                "fluid[1].box", "overlaps fluid[0]", location="--set fluid[1]")
        refused("too_many_cells", ["resolution.dx=1e-7"], "resolution.dx", "cells")
        refused("tiny_mass", ["fluid[0].mass=1e-320"], "fluid[0].mass",
                "outside the range this solver accepts")
        refused("huge_density", ["material.rho0=1e308"], "material.rho0",
                "outside the range this solver accepts")
        refused("tiny_dt", ["time.dt=1e-320"], "time.dt", "at most 1e12 steps")
        refused("light_speed", ["fluid[0].velocity=[1e308, 0]"], "fluid[0].velocity[0]",
                "expected a number in (-299792458, 299792458)", location="--set fluid[0].velocity")
        refused("huge_domain", ["domain.hi=[1e308, 1]"], "domain.hi[0]", "expected a number in",
                location="--set domain.hi")
        refused("name_leaves_out", ["name=.."], "name", "starting with a letter")
        refused("long_name", ["name=" + "a" * 300], "name", "at most 100")
        scenarios.append(Scenario("memory_bound", good, ["--max-memory", "1e-6"],
                                  key="resolution.dx", location=f"{good}:5",
                                  text="above the bound of"))

        # Good input: --validate succeeds, writes nothing, warns once.
        scenarios.append(Scenario("validate_good", good, ["--validate"], status=0))
        scenarios.append(Scenario("validate_warning", good, ["--validate", "--set", "method.eps=0.1"],
                                  status=0, warning="method.eps"))

        failed = 0
        for s in scenarios:
            workdir = tempfile.mkdtemp(prefix=s.name + "_", dir=scratch)
            failures = run(mpiexec, args.ranks, binary, s, workdir)
            print(f"{'FAIL' if failures else 'ok  '}  {s.name}", flush=True)
            for f in failures:
                print("      " + f.replace("\n", "\n      "))
            failed += bool(failures)
        for s in skipped:
            print(f"skip  {s}")
        print(f"{len(scenarios) - failed} of {len(scenarios)} scenarios passed")
        return 1 if failed else 0
    finally:
        for root, dirs, _ in os.walk(scratch):
            for d in dirs:
                os.chmod(os.path.join(root, d), stat.S_IRWXU)
        try:
            os.chmod(os.path.join(scratch, "files", "locked.yaml"), stat.S_IRUSR | stat.S_IWUSR)
        except OSError:
            pass
        shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
