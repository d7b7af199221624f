#!/usr/bin/env bash
# Copies a consistent snapshot of a running (or finished) `ite map` run directory into DEST:
# map.toml, the payload it names, stats.csv and config.toml; checks it with `ite map info`.
# Usage: scripts/snapshot_map.sh RUN_DIR DEST_DIR [ITE_BINARY]
set -euo pipefail
run=$1; dest=$2; ite=${3:-build/release/ite}
for attempt in 1 2 3 4 5; do
  tmp=$(mktemp -d)
  cp "$run/map.toml" "$tmp/map.toml"
  payload=$(sed -n "s/^file = '\(.*\)'$/\1/p; s/^file = \"\(.*\)\"$/\1/p" "$tmp/map.toml" | head -1)
  if cp "$run/$payload" "$tmp/$payload" 2>/dev/null && cp "$run/stats.csv" "$run/config.toml" "$tmp/" \
     && "$ite" map info "$tmp" > /dev/null 2>&1; then
    # stats.csv may be newer than the header: keep the rows the checkpoint has
    gens=$(sed -n 's/^generations = \([0-9]*\)$/\1/p' "$tmp/map.toml" | head -1)
    head -n $((gens + 1)) "$tmp/stats.csv" > "$tmp/stats.trimmed" && mv "$tmp/stats.trimmed" "$tmp/stats.csv"
    mkdir -p "$dest"
    rm -f "$dest"/map.*.bin
    cp "$tmp"/* "$dest"/
    rm -rf "$tmp"
    "$ite" map info "$dest"
    exit 0
  fi
  rm -rf "$tmp"
  sleep 1
done
echo "snapshot_map: no consistent snapshot of $run after 5 attempts" >&2
exit 1
