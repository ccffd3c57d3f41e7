#!/usr/bin/env bash
# The main job: install what is missing, build, open the GUI (on the built-in
# simulator unless arguments say otherwise, e.g. --source camera:0).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
scripts/build.sh
if [ -z "${DISPLAY:-}" ] && [ -z "${WAYLAND_DISPLAY:-}" ]; then
  echo "gui: no display; running under Xvfb (use --screenshot FILE to see something)" >&2
  exec xvfb-run -a -s "-screen 0 1600x1000x24" "${BUILD_DIR:-build}/app/sightline" "$@"
fi
exec "${BUILD_DIR:-build}/app/sightline" "$@"
