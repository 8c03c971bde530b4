#!/usr/bin/env bash
# Sets everything up and runs every test (C++ and Python) through ctest,
# under Xvfb for the tests that open a window; then, in a second build
# directory configured with -DSLITLIGHT_SANITIZE=ON, the whole suite again
# under AddressSanitizer and UndefinedBehaviorSanitizer, which fails on any
# report (SLITLIGHT_SANITIZED_RUN=0 skips it). Then the ParaView plugin's
# pvbatch tests (tools/paraview.sh), skipped with a message where ParaView's
# packages cannot be had (SLITLIGHT_PARAVIEW_RUN=0 skips them).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SLITLIGHT_BUILD_DIR:-$here/build}"
bash "$here/tools/setup.sh"
run_ctest() {
  # -noreset: without it a second window in one run can abort the X connection.
  (cd "$1" && xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" \
    ctest --output-on-failure --timeout 1200 "${@:2}")
}
# Both runs go on when the first fails; the script fails if either did.
status=0
run_ctest "$build" "$@" || status=$?

if [ "${SLITLIGHT_SANITIZED_RUN:-1}" != "0" ]; then
  asan="${SLITLIGHT_SANITIZE_BUILD_DIR:-$build-sanitize}"
  SLITLIGHT_BUILD_DIR="$asan" SLITLIGHT_CMAKE_ARGS="${SLITLIGHT_CMAKE_ARGS:-} -DSLITLIGHT_SANITIZE=ON" \
    bash "$here/tools/setup.sh"
  # The tests' environment (Testing/CMakeLists.txt) makes the first report
  # stop its process (failing its test) and writes ASan's reports here,
  # children's included.
  reports="$asan/sanitizer-reports"
  rm -rf "$reports"
  mkdir -p "$reports"
  run_ctest "$asan" "$@" || status=$?
  if [ -n "$(ls -A "$reports")" ]; then
    echo "test.sh: sanitizer reports in $reports:" >&2
    cat "$reports"/* >&2
    status=1
  fi
fi
if [ "${SLITLIGHT_PARAVIEW_RUN:-1}" != "0" ]; then
  SLITLIGHT_PARAVIEW_OPTIONAL=1 bash "$here/tools/paraview.sh" || status=$?
fi
exit "$status"
