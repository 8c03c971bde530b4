#!/usr/bin/env bash
# Builds the ParaView plugin (ParaView/) against Debian 12's ParaView 5.11 and
# runs its pvbatch tests, without touching the system VTK.
#
# Why this detour: python3-paraview (pvpython, ParaView's Python packages and
# wrapping hierarchy files) conflicts with python3-vtk9 (both ship
# dist-packages/vtkmodules): installing it would remove python3-vtk9 and
# libvtk9-dev. ParaView's CMake config needs its files, so:
#   1. the libraries ParaView needs (none conflicts) are apt-get installed;
#   2. paraview, paraview-dev and python3-paraview are only downloaded and
#      extracted (dpkg-deb -x) into a cache outside the repository;
#   3. configure, build and tests run in a private mount namespace
#      (unshare -m) where the extracted /usr is overlaid on the real one and
#      ParaView's vtkmodules hides the system's. Nothing outside that
#      namespace sees it.
#
# Usage (as root, or with sudo):
#   bash tools/paraview.sh [ctest arguments]   set up, build, run the plugin's tests
#   bash tools/paraview.sh --run CMD [ARGS]    set up, build, then run CMD in that
#       environment with the plugin on PV_PLUGIN_PATH, under Xvfb when there is
#       no DISPLAY (e.g. --run pvbatch script.py; --run paraview for the GUI)
# Environment:
#   SLITLIGHT_PARAVIEW_CACHE      where the packages go (/var/cache/slitlight-paraview)
#   SLITLIGHT_PARAVIEW_BUILD_DIR  the build directory (<repo>/build-paraview)
#   SLITLIGHT_PARAVIEW_CMAKE_ARGS more arguments for its configure
#   SLITLIGHT_PARAVIEW_OPTIONAL=1 exit 0 with a message when ParaView cannot be
#                                 had (no apt, no root, packages not downloadable):
#                                 tools/test.sh sets it.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cache="${SLITLIGHT_PARAVIEW_CACHE:-/var/cache/slitlight-paraview}"
build="${SLITLIGHT_PARAVIEW_BUILD_DIR:-$here/build-paraview}"
pv_packages=(paraview paraview-dev python3-paraview)

unavailable() {
  if [ "${SLITLIGHT_PARAVIEW_OPTIONAL:-0}" = "1" ]; then
    echo "paraview.sh: SKIPPED, ParaView plugin not built or tested: $*" >&2
    exit 0
  fi
  echo "paraview.sh: $*" >&2
  exit 1
}

# The inner half: run inside the private mount namespace (see the bottom).
if [ "${1:-}" = "--inside-namespace" ]; then
  shift
  root="$cache/root"
  # Extracted files first, the system's beneath (read-only: nothing is written).
  mount -t overlay slitlight-paraview -o "lowerdir=$root/usr:/usr" /usr
  # ParaView's vtkmodules whole, not merged with python3-vtk9's.
  mount --bind "$root/usr/lib/python3/dist-packages/vtkmodules" /usr/lib/python3/dist-packages/vtkmodules
  pvcmake="$(ls -d /usr/lib/*/cmake/paraview-* | head -n1)"
  cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DPython3_EXECUTABLE=/usr/bin/python3 -DParaView_DIR="$pvcmake" -DVTK_DIR="$pvcmake/vtk" \
    -DSLITLIGHT_PARAVIEW_PLUGIN=ON -DSLITLIGHT_BUILD_TESTING=OFF -DSLITLIGHT_BUILD_EXAMPLES=OFF \
    ${SLITLIGHT_PARAVIEW_CMAKE_ARGS:-} >"$build.configure.log" 2>&1 \
    || { cat "$build.configure.log" >&2; exit 1; }
  cmake --build "$build" -- -j"$(nproc)" >&2
  if [ "${1:-}" = "--run" ]; then
    shift
    export PV_PLUGIN_PATH="$build/lib/paraview-plugins/SlitLightPlugin"
    export PYTHONPATH="$build/lib/python3/dist-packages${PYTHONPATH:+:$PYTHONPATH}"
    # Headless (no DISPLAY): under Xvfb, as the tests.
    [ -n "${DISPLAY:-}" ] || set -- xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" "$@"
    exec "$@"
  fi
  cd "$build"
  # -noreset: without it a second window in one run can abort the X connection.
  exec xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" \
    ctest --output-on-failure --timeout 1200 -L paraview "$@"
fi

command -v apt-get >/dev/null && command -v dpkg-deb >/dev/null || unavailable "needs Debian's apt-get and dpkg-deb"
sudo_cmd=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || unavailable "needs root (mount namespace and apt-get)"
  sudo_cmd="sudo"
fi
# The build tools (tools/setup.sh's, less the system VTK this build does not use).
tools=(cmake ninja-build g++ libglm-dev xvfb xauth python3-numpy)
missing=()
for p in "${tools[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  $sudo_cmd apt-get update -qq || true
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

# 1. What ParaView needs, installed (a simulated install of paraview says
#    what; python3-paraview needs nothing beyond paraview's), less the three
#    packages themselves. openmpi-bin gives mpirun for distributed tests.
list_needed() {
  apt-get install -s --no-install-recommends paraview paraview-dev openmpi-bin 2>/dev/null \
    | awk '$1 == "Inst" { print $2 }' | grep -v -x -e paraview -e paraview-dev || true
}
needed=$(list_needed)
if [ -z "$needed" ] && ! apt-cache show paraview >/dev/null 2>&1; then
  $sudo_cmd apt-get update -qq || true
  needed=$(list_needed)
fi
apt-cache show paraview >/dev/null 2>&1 || unavailable "no paraview package in apt's lists"
if [ -n "$needed" ]; then
  echo "paraview.sh: installing what ParaView needs: $(echo $needed | wc -w) packages" >&2
  # shellcheck disable=SC2086
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends $needed >&2 \
    || unavailable "apt-get install of ParaView's dependencies failed"
fi

# 2. The three packages, downloaded and extracted once per version.
version="$(apt-cache policy paraview | awk '/Candidate:/ { print $2 }')"
stamp="$cache/root/.slitlight-$version"
if [ ! -e "$stamp" ]; then
  $sudo_cmd mkdir -p "$cache/debs"
  $sudo_cmd rm -rf "$cache/root" "$cache/debs"/*.deb
  (cd "$cache/debs" && $sudo_cmd apt-get download "${pv_packages[@]/%/=$version}" >&2) \
    || unavailable "apt-get download ${pv_packages[*]} failed"
  for deb in "$cache/debs"/*.deb; do
    $sudo_cmd dpkg-deb -x "$deb" "$cache/root"
  done
  $sudo_cmd touch "$stamp"
fi

# 3. Configure, build and test in a private mount namespace.
exec $sudo_cmd env SLITLIGHT_PARAVIEW_CACHE="$cache" SLITLIGHT_PARAVIEW_BUILD_DIR="$build" \
  SLITLIGHT_PARAVIEW_CMAKE_ARGS="${SLITLIGHT_PARAVIEW_CMAKE_ARGS:-}" \
  unshare --mount --propagation private bash "$here/tools/paraview.sh" --inside-namespace "$@"
