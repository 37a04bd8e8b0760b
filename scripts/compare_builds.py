#!/usr/bin/python3
"""Runs the same short cases with two builds of hybridsph and checks that every dataset of
every snapshot is bitwise the same: the native build (-march=native) against the portable one
(any x86-64). Both compile with -ffp-contract=off, so each floating-point operation rounds as
written whatever the instruction set; this checks that nothing else (a library's vector code
path, a reordered reduction) makes them differ. .ci/run calls it.

    compare_builds.py [--native build/release/hybridsph] [--portable build/portable/hybridsph]

Exit status 0 when every snapshot is bitwise equal, 1 otherwise.
"""
import argparse
import glob
import os
import subprocess
import sys
import tempfile

import h5py

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# Each method on a liquid case (2D and 3D) and the gas method on Sod: short runs, 1 rank.
CASES = [
    ("dam_break_2d.yaml", ["time.end=0.1", "output.interval=0.05"]),
    ("dam_break_2d.yaml", ["time.end=0.1", "output.interval=0.05", "method.type=pcisph"]),
    ("dam_break_2d.yaml", ["time.end=0.1", "output.interval=0.05", "method.type=hybrid"]),
    ("dam_break_3d.yaml", ["time.end=0.01", "output.interval=0.005", "method.type=dfsph"]),
    ("sod_equal_mass.yaml", []),
]


def run(binary, case, sets, out):
    cmd = [binary, os.path.join(ROOT, "cases", case), "--output", out, "--quiet"]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True)


def differing(a_dir, b_dir):
    """Names of the datasets that differ, per snapshot of a_dir (missing ones included)."""
    found = {}
    for a_file in sorted(glob.glob(os.path.join(a_dir, "snapshot_*.h5"))):
        b_file = os.path.join(b_dir, os.path.basename(a_file))
        names = []
        with h5py.File(a_file) as a, h5py.File(b_file) as b:
            def visit(name, obj):
                if isinstance(obj, h5py.Dataset) and (
                        name not in b or obj[()].tobytes() != b[name][()].tobytes()):
                    names.append(name)
            a.visititems(visit)
        if names:
            found[os.path.basename(a_file)] = names
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--native", default=os.path.join(ROOT, "build", "release", "hybridsph"))
    ap.add_argument("--portable", default=os.path.join(ROOT, "build", "portable", "hybridsph"))
    args = ap.parse_args()
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        for k, (case, sets) in enumerate(CASES):
            dirs = [os.path.join(tmp, f"{k}_{name}") for name in ("native", "portable")]
            run(args.native, case, sets, dirs[0])
            run(args.portable, case, sets, dirs[1])
            count = len(glob.glob(os.path.join(dirs[0], "snapshot_*.h5")))
            diff = differing(*dirs)
            label = f"{case} {' '.join(sets)}"
            if count == 0 or diff:
                failures += 1
                print(f"DIFFER  {label}: {diff or 'no snapshots'}")
            else:
                print(f"bitwise {label}: {count} snapshots")
    print(f"native against portable: {len(CASES) - failures} passed, {failures} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
