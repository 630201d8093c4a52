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
# The go/no-go map of sepang-buildable's optimum against the paper's design (run from the
# repository root: the figure and report name the files as given here).
"$bin" map problems/sepang-buildable.json --design results/sepang-buildable/result.json \
  --design problems/sepang-table6.json --units data/sepang-units.csv --wide \
  --out results/sepang-buildable/map.svg > results/sepang-buildable/map.md 2> /dev/null
echo "results/ regenerated"
