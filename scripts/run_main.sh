#!/usr/bin/env bash
# The README's main job: install, build, show the paper's reference tripod gait on the
# simulated hexapod, intact and with a leg removed, then adapt to the damage with M-BOA.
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
echo
echo "== Intelligent Trial and Error: with leg 3 removed, M-BOA searches the shipped map =="
echo "== (data/maps/hexapod_duty) for a gait that works, trial by trial                  =="
build/release/ite adapt --damage missing:3
