#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the 2D dam break on 2 MPI ranks.
# Usage: scripts/run_dam_break.sh [OUTPUT_DIR] [extra hybridsph arguments, e.g. --set ...]
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/steps.sh
step "installing missing Debian packages" install.log bash scripts/install_deps.sh
step "building build/release/hybridsph" build.log bash scripts/build.sh
out="${1:-out/dam_break_2d}"
shift || true
[ "$(id -u)" -eq 0 ] && export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
echo "-- running the 2D dam break on 2 MPI ranks into $out"
# --overwrite: the main job may be run again into the same folder.
mpirun -np 2 --oversubscribe build/release/hybridsph cases/dam_break_2d.yaml --output "$out" \
  --overwrite "$@"
echo
echo "ParaView: open $out/series.xmf (fluid, all time steps) and $out/walls.xmf (tank walls);"
echo "          headless: bash scripts/render_views.sh $out   (PNG files in $out/views)"
echo "Summary:  $out/summary.json"
