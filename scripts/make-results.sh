#!/usr/bin/env bash
# Regenerates everything in results/ from problems/ (the one documented command):
#   scripts/make-results.sh
# Tests check that the committed files match what these commands print now.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=target/release/trackopt
"$bin" reproduce --wide > results/reproduction.md
for p in sepang-max-te sepang-min-footprint sepang-buildable sepang-robust; do
  "$bin" solve "problems/$p.json" --quiet --out "results/$p" > /dev/null
  "$bin" sensitivity "problems/$p.json" --quiet --out "results/$p" > /dev/null
done
for p in kubota-rc20p-calibrate kubota-rc20p-calibrate-wide; do
  "$bin" calibrate "problems/$p.json" --out "results/$p" > /dev/null
done
"$bin" figures --out results/figures > /dev/null
echo "results/ regenerated"
