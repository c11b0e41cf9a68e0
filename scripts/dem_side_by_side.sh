#!/usr/bin/env bash
# DEM throughput on the seed's settled bed, fluidbed and LIGGGHTS in interleaved rounds,
# so that both codes see the same state of a shared machine (docs/performance.md).
# Optional: it needs LIGGGHTS (Debian's `liggghts` package, installed by
# scripts/liggghts/run.sh when apt-get can); without it, it says how to get it and
# exits 0. Run from the repository root:
#   bash scripts/dem_side_by_side.sh [ROUNDS]      (default 3 rounds)
# Each round: LIGGGHTS 3D on one core (particle-steps per CPU second of its process),
# then fluidbed's deposit example planar and 3D on 1 and 2 threads.
set -euo pipefail
rounds=${1:-3}
peer=scripts/liggghts/run.sh
if ! bash "$peer" --ensure; then
  echo "dem_side_by_side: skipped, LIGGGHTS is not available (see above)."
  exit 0
fi
cargo build --release --example deposit
deposit=target/release/examples/deposit
for r in $(seq 1 "$rounds"); do
  echo "round $r $(date +%T)"
  # A fresh folder per round for the peer's run.
  dir=$(mktemp -d "${TMPDIR:-/tmp}/liggghts_round_XXXXXX")
  bash "$peer" "$dir" | grep -E "particle-steps per CPU second|no CPU time"
  for mode in planar 3d; do
    for threads in 1 2; do
      "$deposit" --"$mode" --threads "$threads" 2>/dev/null | python3 -c \
        "import json,sys; d=json.load(sys.stdin); print('fluidbed $mode $threads', d['dense_particle_steps_per_second'])"
    done
  done
done
