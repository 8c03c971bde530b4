#!/usr/bin/env bash
# Sets everything up and runs every test (C++ and Python) through ctest,
# under Xvfb for the tests that open a window.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SLITLIGHT_BUILD_DIR:-$here/build}"
bash "$here/tools/setup.sh"
cd "$build"
# -noreset: without it a second window in one run can abort the X connection.
xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" \
  ctest --output-on-failure --timeout 1200 "$@"
