#!/bin/bash
# Makes a finished hexapod map run the shipped map (data/maps/hexapod_duty: the default of
# `ite adapt`, `ite experiment` and the README's demo): copies it with scripts/snapshot_map.sh
# and re-records the golden cases that print the shipped map. Run from the repository root after
# building build/release; review `git diff` before committing (docs/map_building.md, "Shipping
# a map").
#   scripts/ship_hexapod_map.sh data/map_building/runs/iso_cma_opt_s1
set -euo pipefail
run=${1:?usage: scripts/ship_hexapod_map.sh RUN_DIR}
ite=${ITE:-build/release/ite}
[[ -x $ite ]] || { echo "ship_hexapod_map: $ite: not built (set ITE=path/to/ite)" >&2; exit 2; }
[[ -f $run/map.toml ]] || { echo "ship_hexapod_map: $run/map.toml: no such file (expected a map run folder)" >&2; exit 2; }
grep -q "^robot = 'hexapod'" "$run/map.toml" || { echo "ship_hexapod_map: $run is not a hexapod map" >&2; exit 2; }
# a run holds an flock on .ite.lock (its text: pid and host) for its life
if [[ -e $run/.ite.lock ]] && ! flock -n "$run/.ite.lock" true; then
  echo "ship_hexapod_map: $run is still running ($(cat "$run/.ite.lock")); ship a finished run" >&2
  exit 2
fi
scripts/snapshot_map.sh "$run" data/maps/hexapod_duty "$ite"
# the golden cases whose output depends on the shipped map
only=()
for c in adapt_hexapod_ite adapt_hexapod_random adapt_hexapod_bo-noprior adapt_hexapod_bo-params \
         adapt_hexapod_policy-gradient adapt_hexapod_slope adapt_external experiment_damage \
         experiment_knockouts; do
  only+=(--only "$c")
done
python3 tests/golden/golden.py record --ite "$ite" --data data tests/golden/expected "${only[@]}"
python3 tests/golden/golden.py check --ite "$ite" --data data tests/golden/expected "${only[@]}"
echo "ship_hexapod_map: data/maps/hexapod_duty is now $run; golden cases re-recorded and checked"
