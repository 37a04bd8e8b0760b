#!/usr/bin/env bash
# Renders the standard views of a run to PNG (scripts/render_views.py), headless or not:
#   bash scripts/render_views.sh OUTPUT_DIR [render_views.py options]
# Without a display it runs pvpython under xvfb-run: Debian 12's pvpython (ParaView 5.11) needs
# an X server to render, even off screen, and segfaults at the first render without one.
# -noreset: by default Xvfb resets when its last client disconnects, and pvpython's first
# connection (its OpenGL capability check) is such a client, so the render that follows it
# found the server resetting ("bad X server connection") about one run in two.
set -euo pipefail
here=$(dirname "$0")
if [ -n "${DISPLAY:-}" ]; then
  exec pvpython "$here/render_views.py" "$@"
fi
exec xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" pvpython "$here/render_views.py" "$@"
