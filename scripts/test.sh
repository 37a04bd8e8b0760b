#!/usr/bin/env bash
# The test command: installs what is missing (ParaView's pvpython included), builds, and runs
# every test except those labelled slow. Pass --slow to run only the slow ones, --all for all.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/steps.sh
step "installing missing Debian packages" install.log bash scripts/install_deps.sh --with-paraview
step "building build/release (tests included)" build.log bash scripts/build.sh
echo "-- running ctest"
start=$(date +%s)
status=0
case "${1:-}" in
  --slow) ctest --preset slow || status=$? ;;
  --all) ctest --test-dir build/release --output-on-failure --timeout 600 || status=$? ;;
  *) ctest --preset release || status=$? ;;
esac
echo "ctest wall time: $(( $(date +%s) - start )) s"
exit "$status"
