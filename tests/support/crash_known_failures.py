#!/usr/bin/env python3
"""A registered known failure must fail when its program crashes (tests/CMakeLists.txt, "Known
failures"): an expected-failure mark counted a segfault or an MPI abort as the failure.

Lists the entries labelled known_failure (ctest --show-only=json-v1 in BUILD_DIR) and runs each
entry's own command and environment with every argument that names a program built in BUILD_DIR
(hybridsph, a test binary) replaced by a stand-in that crashes, once with SIGSEGV and once with
abort() (SIGABRT); each run must exit non-zero. Prints one line per run.

    crash_known_failures.py CTEST BUILD_DIR
"""
import json
import os
import stat
import subprocess
import sys
import tempfile

CRASHES = {"segv": "kill -SEGV $$", "abort": "kill -ABRT $$"}


def main():
    ctest, build = sys.argv[1], os.path.realpath(sys.argv[2])
    listing = subprocess.run([ctest, "--test-dir", build, "--show-only=json-v1", "-L",
                              "known_failure"], capture_output=True, text=True, check=True)
    tests = json.loads(listing.stdout)["tests"]
    if not tests:
        print("FAIL no entry labelled known_failure")
        return 1
    failures = 0
    with tempfile.TemporaryDirectory(prefix="hybridsph_crash_") as tmp:
        stand_ins = {}
        for name, body in CRASHES.items():
            path = os.path.join(tmp, f"crash_{name}")
            with open(path, "w") as f:
                f.write(f"#!/bin/sh\n{body}\n")
            os.chmod(path, os.stat(path).st_mode | stat.S_IEXEC)
            stand_ins[name] = path
        for t in tests:
            props = {p["name"]: p["value"] for p in t.get("properties", [])}
            env = dict(os.environ)
            for item in props.get("ENVIRONMENT", []):
                key, _, value = item.partition("=")
                env[key] = value
            built = [i for i, a in enumerate(t["command"])
                     if os.path.realpath(a).startswith(build + os.sep) and os.access(a, os.X_OK)]
            if not built:
                print(f"FAIL {t['name']}: no program of {build} in its command")
                failures += 1
                continue
            for name, path in stand_ins.items():
                cmd = [path if i in built else a for i, a in enumerate(t["command"])]
                rc = subprocess.run(cmd, env=env, capture_output=True, text=True,
                                    timeout=120).returncode
                ok = rc != 0
                failures += not ok
                print(f"{'PASS' if ok else 'FAIL'} {t['name']} with its program crashing "
                      f"({name}): exit {rc}{'' if ok else ' (counted as passing)'}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
