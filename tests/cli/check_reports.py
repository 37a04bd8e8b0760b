#!/usr/bin/env python3
"""What the binary tells a user about a case that does not do what it seems to say.

  * A material viscosity without effects.viscosity builds no viscosity: one warning naming the
    key and its line, and how to turn the effect on, printed once by --validate and once at the
    start of a run on 2 ranks; none when effects.viscosity is named. The laminar model of a
    material without viscosity warns too (it adds nothing).
  * An obstacle placed in a fluid block takes that block's particles: --validate, the run's
    header and summary.json's scene.fluid_removed_by_obstacles say how many of which block, and
    the share; the counts agree with the scene without the obstacle. An obstacle that meets no
    fluid is not reported.

Usage: check_reports.py --binary PATH --case GOOD.yaml [--ranks N] -- MPIEXEC [ARGS...]
Standard library only.
"""

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
           "OMPI_MCA_rmaps_base_oversubscribe": "1"}


class Checks:
    def __init__(self, args, scratch):
        self.args, self.scratch, self.failures = args, scratch, []

    def run(self, argv, ranks=1):
        """The binary on `argv` (on `ranks` ranks through mpiexec if > 1): status, out, err."""
        cmd = ([*self.args.mpiexec, "-n", str(ranks)] if ranks > 1 else []) + [self.args.binary,
                                                                                *argv]
        proc = subprocess.run(cmd, cwd=self.scratch, env=dict(os.environ, **MPI_ENV),
                              capture_output=True, text=True, timeout=300)
        return proc.returncode, proc.stdout, proc.stderr

    def case(self, name, extra):
        """good.yaml with `extra` appended; returns its path and the line extra starts on."""
        with open(self.args.case, encoding="utf-8") as f:
            text = f.read()
        if not text.endswith("\n"):
            text += "\n"
        path = os.path.join(self.scratch, name + ".yaml")
        with open(path, "w", encoding="utf-8") as f:
            f.write(text + extra)
        return path, text.count("\n") + 1

    def fail(self, what, out="", err=""):
        self.failures.append(f"{what}\n      stdout {out!r}\n      stderr {err!r}")


def warnings_of(err):
    return [line for line in err.splitlines() if line.startswith("warning: ")]


def check_viscosity(c):
    path, line = c.case("viscous", "material: {rho0: 1000, viscosity: 1.0e-6}\n")
    expected = (f"warning: {path}:{line}: material.viscosity: 1e-06 m^2/s is not applied: the case "
                "names no effects.viscosity, so the fluid is inviscid; add effects: {viscosity: "
                "{model: laminar}} for this viscosity alone, or {model: damped} for it plus the "
                "artificial one (docs/case-file.md, effects)")
    status, out, err = c.run([path, "--validate"], ranks=c.args.ranks)
    if status != 0 or warnings_of(err) != [expected] or err.count("warning") != 1:
        c.fail(f"--validate on {c.args.ranks} ranks: status {status}, expected one warning "
               f"{expected!r}", out, err)
    run_dir = os.path.join(c.scratch, "viscous_run")
    status, out, err = c.run([path, "--quiet", "--output", run_dir, "--set", "time.max_steps=3"],
                             ranks=c.args.ranks)
    if status != 0 or warnings_of(err) != [expected] or err.count("warning") != 1:
        c.fail(f"a run on {c.args.ranks} ranks: status {status}, expected the warning once at "
               "its start", out, err)
    status, out, err = c.run([path, "--validate", "--set", "effects.viscosity={model: laminar}"])
    if status != 0 or warnings_of(err):
        c.fail("material.viscosity with effects.viscosity: a warning", out, err)
    status, out, err = c.run([c.args.case, "--validate", "--set",
                              "effects.viscosity={model: laminar}"])
    laminar = warnings_of(err)
    if status != 0 or len(laminar) != 1 or ": effects.viscosity: model laminar with " \
            "material.viscosity 0 adds no viscosity" not in laminar[0]:
        c.fail("the laminar model without material.viscosity: expected one warning", out, err)


def resolved_fluid(out):
    m = re.search(r"^  particles: (\d+) fluid", out, re.M)
    return int(m.group(1)) if m else None


def check_obstacles(c):
    status, out, err = c.run([c.args.case, "--validate"])
    whole = resolved_fluid(out)
    if status != 0 or whole is None or "obstacles[" in out:
        c.fail("good.yaml --validate: no particle count, or an obstacle report", out, err)
        return
    path, _ = c.case("obstacle", "obstacles:\n  - box: {lo: [0.2, 0], hi: [0.3, 0.2]}\n"
                                 "  - box: {lo: [0.7, 0], hi: [0.8, 0.2]}\n")
    status, out, err = c.run([path, "--validate"])
    kept = resolved_fluid(out)
    report = re.findall(r"^  (obstacles\[\d+\] took (\d+) of the (\d+) particles of "
                        r"fluid\[(\d+)\] \(([\d.]+) %\))$", out, re.M)
    if status != 0 or kept is None or len(report) != 1:
        c.fail("--validate with an obstacle in the fluid and one beside it: expected one "
               "report line", out, err)
        return
    line, removed, of, block = report[0][0], int(report[0][1]), int(report[0][2]), report[0][3]
    if not line.startswith("obstacles[0] ") or block != "0" or removed != whole - kept or \
            of != whole or removed == 0 or \
            abs(float(report[0][4]) - 100.0 * removed / of) > 0.01 * 100.0 * removed / of:
        c.fail(f"--validate: {line!r} does not match the scene ({whole} fluid particles without "
               f"the obstacles, {kept} with)", out, err)
    run_dir = os.path.join(c.scratch, "obstacle_run")
    status, out, err = c.run([path, "--output", run_dir, "--set", "time.max_steps=3"],
                             ranks=c.args.ranks)
    if status != 0 or out.count(f"\n  {line}\n") != 1:
        c.fail(f"a run on {c.args.ranks} ranks: status {status}, its header does not say "
               f"{line!r} once", out, err)
        return
    with open(os.path.join(run_dir, "summary.json"), encoding="utf-8") as f:
        summary = json.load(f)
    cuts = summary.get("scene", {}).get("fluid_removed_by_obstacles")
    expected = {"obstacle": 0, "fluid_block": 0, "removed": removed, "of": whole}
    cut = cuts[0] if isinstance(cuts, list) and len(cuts) == 1 else {}
    if {k: cut.get(k) for k in expected} != expected or \
            abs(cut.get("share", -1) - removed / whole) > 1e-12 or \
            summary["particles"]["fluid"] != kept:
        c.fail(f"summary.json scene {summary.get('scene')!r}, particles "
               f"{summary.get('particles')!r}; expected one cut {expected!r} with share "
               f"{removed / whole}, and {kept} fluid")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--binary", required=True)
    parser.add_argument("--case", required=True, help="a valid case file without viscosity")
    parser.add_argument("--ranks", type=int, default=2)
    parser.add_argument("mpiexec", nargs="+")
    args = parser.parse_args()
    args.binary, args.case = os.path.abspath(args.binary), os.path.abspath(args.case)
    scratch = tempfile.mkdtemp(prefix="hybridsph_reports_")
    c = Checks(args, scratch)
    try:
        check_viscosity(c)
        check_obstacles(c)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    for f in c.failures:
        print("FAIL  " + f)
    print(f"{'ok' if not c.failures else f'{len(c.failures)} failures'}")
    return 1 if c.failures else 0


if __name__ == "__main__":
    sys.exit(main())
