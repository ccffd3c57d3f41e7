#!/usr/bin/env bash
# Install what is missing, build with warnings as errors, run every test
# (unit, e2e, gui under Xvfb, benchmark smoke runs).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
# DEBUG_INFO=0 (what CI sets) builds without -g: the tests need no debug
# information and it roughly halves the compile and link time of a cold build.
flags=(-DSIGHTLINE_WERROR=ON)
if [ "${DEBUG_INFO:-1}" = 0 ]; then
  flags+=("-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O2 -DNDEBUG")
fi
BUILD_DIR=${BUILD_DIR:-build} scripts/build.sh "${flags[@]}"
cd "${BUILD_DIR:-build}"
xvfb-run -a -s "-screen 0 1600x1000x24" ctest --output-on-failure -j2 --timeout 300 "$@"
