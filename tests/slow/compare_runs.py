#!/usr/bin/python3
"""Runs a case on 1 and on N ranks and checks that the final snapshots' particle positions are
bitwise identical (the issue's 1e-9 relative is the fallback measure, printed too).

    compare_runs.py MPIEXEC BINARY CASE OUTDIR N [--set key=value ...]
"""
import glob
import os
import subprocess
import sys

import h5py
import numpy as np


def main():
    mpiexec, binary, case, outdir, n = sys.argv[1:6]
    extra = sys.argv[6:]
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    finals = []
    for ranks in ("1", n):
        out = os.path.join(outdir, f"np{ranks}")
        cmd = [mpiexec, "--oversubscribe", "-n", ranks, binary, case, "--output", out, "--quiet", "--overwrite"] + extra
        subprocess.run(cmd, env=env, check=True)
        finals.append(sorted(glob.glob(os.path.join(out, "snapshot_*.h5")))[-1])
    a, b = (h5py.File(f, "r") for f in finals)
    xa, xb = a["fluid/position"][:], b["fluid/position"][:]
    if a.attrs["step"] != b.attrs["step"] or xa.shape != xb.shape:
        sys.exit(f"FAILED: different runs: steps {a.attrs['step']} vs {b.attrs['step']}, shapes {xa.shape} vs {xb.shape}")
    rel = np.abs(xa - xb).max() / np.abs(xa).max()
    print(f"{len(xa)} particles, step {a.attrs['step']}, t = {a.attrs['time']}: "
          f"bitwise {np.array_equal(xa, xb)}, max relative difference {rel:.3e}")
    if not np.array_equal(xa, xb):
        sys.exit("FAILED: positions differ between 1 and " + n + " ranks")


if __name__ == "__main__":
    main()
