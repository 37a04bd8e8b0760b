#!/usr/bin/env python3
"""Every case under cases/ as a user runs it: `--validate` accepts it (exit status 0) and a run
of a few steps (--set time.max_steps=N) ends with exit status 0 and a summary.json.

Usage: check_cases.py --binary PATH --cases DIR [--ranks N] [--steps N] [-- MPIEXEC [ARGS...]]
"""
import argparse
import glob
import os
import subprocess
import sys
import tempfile

MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
           "OMPI_MCA_rmaps_base_oversubscribe": "1"}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--binary", required=True)
    parser.add_argument("--cases", required=True)
    parser.add_argument("--ranks", type=int, default=2)
    parser.add_argument("--steps", type=int, default=3)
    parser.add_argument("mpiexec", nargs="*")
    args = parser.parse_args()
    cases = sorted(glob.glob(os.path.join(os.path.abspath(args.cases), "*.yaml")))
    if not cases:
        print(f"no case under {args.cases}")
        return 1
    failed = []
    with tempfile.TemporaryDirectory(prefix="hybridsph_cases_") as scratch:
        for case in cases:
            name = os.path.splitext(os.path.basename(case))[0]
            env = dict(os.environ, **MPI_ENV)
            problems = []
            proc = subprocess.run([args.binary, case, "--validate"], env=env, capture_output=True,
                                  text=True, timeout=300)
            if proc.returncode != 0:
                problems.append(f"--validate: exit status {proc.returncode}\n{proc.stderr}")
            out = os.path.join(scratch, name)
            cmd = (args.mpiexec + ["-n", str(args.ranks)] if args.mpiexec else []) + [
                args.binary, case, "--quiet", "--output", out,
                "--set", f"time.max_steps={args.steps}"]
            proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
            if proc.returncode != 0:
                problems.append(f"{' '.join(cmd)}: exit status {proc.returncode}\n{proc.stderr}")
            elif not os.path.exists(os.path.join(out, "summary.json")):
                problems.append(f"{' '.join(cmd)}: no summary.json")
            print(f"{'FAIL' if problems else 'ok  '}  {name}", flush=True)
            for p in problems:
                print("      " + p.rstrip().replace("\n", "\n      "))
            if problems:
                failed.append(name)
    print(f"{len(cases) - len(failed)} of {len(cases)} cases validate and run {args.steps} steps")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
