#!/usr/bin/env bash
# Sets everything up and renders the embedded default scene to a PNG.
# Usage: bash tools/run.sh [OUT.png]   (default: out/default.png)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/tools/setup.sh"
out="${1:-$here/out/default.png}"
mkdir -p "$(dirname "$out")"
PYTHONPATH="${SLITLIGHT_BUILD_DIR:-$here/build}/lib/python3/dist-packages${PYTHONPATH:+:$PYTHONPATH}" \
  /usr/bin/python3 -m slitlight render -o "$out"
