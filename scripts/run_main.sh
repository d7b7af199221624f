#!/usr/bin/env bash
# The README's main job: install, build, and show the paper's reference tripod gait on the
# simulated hexapod, intact and with a leg removed.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j2
echo
echo "== the reference tripod gait, intact =="
build/release/ite eval --reference
echo
echo "== the same gait with the middle right leg (leg 1) removed =="
build/release/ite eval --reference --damage missing:1
echo
echo "== with the rear left leg (leg 3) removed: the body falls =="
build/release/ite eval --reference --damage missing:3
