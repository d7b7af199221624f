#!/bin/bash
# Makes a finished hexapod map run the shipped map (data/maps/hexapod_duty: the default of
# `ite adapt`, `ite experiment` and the README's demo) and re-records the golden cases that print
# it. Run from the repository root after building build/release; review `git diff` before
# committing (docs/map_building.md, "Shipping a map").
#   scripts/ship_hexapod_map.sh data/map_building/runs/iso_cma_opt_s1
set -euo pipefail
run=${1:?usage: scripts/ship_hexapod_map.sh RUN_DIR}
ite=${ITE:-build/release/ite}
dest=data/maps/hexapod_duty
for f in config.toml map.toml stats.csv; do
  [[ -f $run/$f ]] || { echo "ship_hexapod_map: $run/$f: no such file (expected a map run folder)" >&2; exit 2; }
done
bin=$(sed -n "s/^file = '\(map\.[0-9]*\.bin\)'$/\1/p" "$run/map.toml")
[[ -n $bin && -f $run/$bin ]] || { echo "ship_hexapod_map: $run/map.toml names no payload file that exists (file = '$bin')" >&2; exit 2; }
[[ -x $ite ]] || { echo "ship_hexapod_map: $ite: not built (set ITE=path/to/ite)" >&2; exit 2; }
grep -q "^robot = 'hexapod'" "$run/map.toml" || { echo "ship_hexapod_map: $run is not a hexapod map" >&2; exit 2; }
[[ ! -e $run/.ite.lock ]] || ! kill -0 "$(cat "$run/.ite.lock")" 2>/dev/null \
  || { echo "ship_hexapod_map: $run is still running (pid $(cat "$run/.ite.lock"))" >&2; exit 2; }
rm -f "$dest"/config.toml "$dest"/map.toml "$dest"/stats.csv "$dest"/map.*.bin
cp "$run/config.toml" "$run/map.toml" "$run/stats.csv" "$run/$bin" "$dest/"
"$ite" map info "$dest" 2>/dev/null | head -20 || true
# the golden cases whose output depends on the shipped map
cases=(adapt_hexapod_ite adapt_hexapod_random adapt_hexapod_bo-noprior adapt_hexapod_bo-params
       adapt_hexapod_policy-gradient adapt_hexapod_slope adapt_external experiment_damage
       experiment_knockouts)
only=()
for c in "${cases[@]}"; do only+=(--only "$c"); done
python3 tests/golden/golden.py record --ite "$ite" --data data tests/golden/expected "${only[@]}"
python3 tests/golden/golden.py check --ite "$ite" --data data tests/golden/expected "${only[@]}"
echo "ship_hexapod_map: $dest is now $run ($bin); golden cases re-recorded and checked"
