#!/usr/bin/env bash
# The README's main job, the full demo on the built-in default: install, build, then
#  1. the paper's reference tripod gait on the simulated hexapod, intact and with leg 3 removed;
#  2. Intelligent Trial and Error: M-BOA searches the shipped map for a gait that works without
#     the leg, trial by trial, with live progress;
#  3. the results in a folder named at the end: the trace (CSV), the adaptation result (JSON),
#     the map figure, the adaptation figures and videos of the reference and compensatory gaits.
# Usage: scripts/run_main.sh [DAMAGE] (default missing:3; any `ite adapt --damage` value)
set -euo pipefail
cd "$(dirname "$0")/.."
damage=${1:-missing:3}
scripts/install_deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j2
ite=build/release/ite
python=/usr/bin/python3
out=results/demo-$(date -u +%Y%m%d-%H%M%S)
mkdir -p "$out"

echo
echo "== 1. the reference tripod gait, intact, then with the damage ($damage) =="
$ite eval --reference
$ite eval --reference --damage "$damage" --variant adaptation
echo
echo "== 2. Intelligent Trial and Error with the shipped map (data/maps/hexapod_duty) =="
$ite adapt --damage "$damage" --trace "$out/trace.csv" --json > "$out/result.json"
echo
echo "== 3. figures and videos =="
$ite plot map data/maps/hexapod_duty --out "$out/map.png"
$ite plot progress data/maps/hexapod_duty --out "$out/map_progress.png"
$ite plot adapt "$out/trace.csv" --out "$out/adaptation"
best=$($python -c 'import json,sys; print(" ".join(repr(v) for v in json.load(open(sys.argv[1]))["best_params"]))' "$out/result.json")
$ite render --params "$best" --damage "$damage" --out "$out/compensatory_gait.mp4" --quiet
$ite render --reference --damage "$damage" --out "$out/reference_gait_damaged.mp4" --quiet
$python - "$out/result.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
print(f"\nIT&E: {r['trials']} trials, best {r['best_performance']:.2f} m in 5 s "
      f"(the reference gait: {r['reference_performance']:.2f} m with the same damage)")
PY
echo
echo "Results in $out/:"
ls -1 "$out" "$out/adaptation" | sed 's/^/  /'
