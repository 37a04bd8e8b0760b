#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the 2D dam break on 2 MPI ranks.
# Usage: scripts/run_dam_break.sh [OUTPUT_DIR] [extra hybridsph arguments, e.g. --set ...]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh >/dev/null
out="${1:-out/dam_break_2d}"
shift || true
[ "$(id -u)" -eq 0 ] && export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# --overwrite: the main job may be run again into the same folder.
mpirun -np 2 build/release/hybridsph cases/dam_break_2d.yaml --output "$out" --overwrite "$@"
echo
echo "ParaView: open $out/series.xmf (fluid, all time steps) and $out/walls.xmf (tank walls)."
echo "Summary:  $out/summary.json"
