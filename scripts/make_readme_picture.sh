#!/usr/bin/env bash
# Re-makes the README's picture, docs/images/dam_break_2d.png: the main job's fluid coloured by
# velocity magnitude at t = 0, 0.35, 0.65 and 1 s. Runs the main job (scripts/run_dam_break.sh)
# first if its output, out/dam_break_2d, is missing or incomplete; then renders with
# scripts/render_views.sh (pvpython under xvfb-run; installing ParaView's pvpython and xvfb if
# missing).
# Usage: scripts/make_readme_picture.sh [--rerun]   (--rerun: run the main job again first)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/steps.sh
out=out/dam_break_2d
if [ "${1:-}" = "--rerun" ] || ! grep -qs '"status": "completed"' "$out/summary.json"; then
  bash scripts/run_dam_break.sh "$out"
fi
step "installing ParaView's pvpython and xvfb" install.log bash scripts/install_deps.sh --with-paraview
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "-- rendering $out with ParaView (scripts/render_views.sh)"
render() {
  bash scripts/render_views.sh "$out" --out "$tmp" --fields velocity \
    --times 0 0.35 0.65 1.0 > "$tmp/render.log" 2>&1
}
if ! render; then
  tail -n 20 "$tmp/render.log" >&2
  echo "make_readme_picture.sh: rendering failed (log above)" >&2
  exit 1
fi
mkdir -p docs/images
cp "$tmp/velocity.png" docs/images/dam_break_2d.png
echo "-- wrote docs/images/dam_break_2d.png ($(( $(stat -c %s docs/images/dam_break_2d.png) / 1024 )) KiB)"
