#!/usr/bin/env bash
# Install what is missing, build with warnings as errors, run every test
# (unit, e2e, gui under Xvfb, benchmark smoke runs).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
BUILD_DIR=${BUILD_DIR:-build} scripts/build.sh -DSIGHTLINE_WERROR=ON
cd "${BUILD_DIR:-build}"
xvfb-run -a -s "-screen 0 1600x1000x24" ctest --output-on-failure -j2 --timeout 300 "$@"
