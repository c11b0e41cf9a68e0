#!/usr/bin/env bash
# DEM throughput of the seed's settled bed, fluidbed and LIGGGHTS interleaved, so both
# codes see the same machine state (docs/performance.md). Run from the repository root:
#   bash scripts/dem_side_by_side.sh [ROUNDS]
set -euo pipefail
rounds=${1:-3}
cargo build --release -p dem-contact --example deposit
deposit=target/release/examples/deposit
for r in $(seq 1 "$rounds"); do
  echo "round $r $(date +%T)"
  # A fresh folder each round: the peer's CPU stamps are appended to a log in it.
  dir=$(mktemp -d /tmp/liggghts_round_XXXX)
  bash ../shared/peers/liggghts/run.sh "$dir" 2>&1 | grep -E "DENSE \("
  for mode in planar 3d; do
    for threads in 1 2; do
      "$deposit" --"$mode" --threads "$threads" 2>/dev/null | python3 -c \
        "import json,sys; d=json.load(sys.stdin); print('fluidbed $mode $threads', d['dense_particle_steps_per_second'])"
    done
  done
done
