#!/usr/bin/env bash
# Regenerates everything in results/ from problems/ (the one documented command):
#   scripts/make-results.sh
# Tests check that the committed files match what these commands print now.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=target/release/trackopt
"$bin" reproduce --wide --html results/reproduction.html > results/reproduction.md
for p in sepang-max-te sepang-min-footprint sepang-buildable sepang-robust; do
  "$bin" solve "problems/$p.json" --quiet --out "results/$p" > /dev/null
  "$bin" sensitivity "problems/$p.json" --quiet --out "results/$p" > /dev/null
done
for p in kubota-rc20p-calibrate kubota-rc20p-calibrate-wide kubota-rc20p-calibrate-field; do
  "$bin" calibrate "problems/$p.json" --out "results/$p" > /dev/null
done
# The model the Kubota field data support (docs/MODEL.md §7): its optimum, and each optimum
# evaluated under the other model.
"$bin" solve problems/sepang-buildable-field.json --quiet --out results/sepang-buildable-field > /dev/null
"$bin" eval problems/sepang-buildable-field.json --design results/sepang-buildable/result.json --wide \
  > results/sepang-buildable-field/paper-optimum-under-field-model.md
"$bin" eval problems/sepang-buildable.json --design results/sepang-buildable-field/result.json --wide \
  > results/sepang-buildable-field/field-optimum-under-paper-reading.md
"$bin" figures --out results/figures > /dev/null
# The go/no-go map of sepang-buildable's optimum against the paper's design (run from the
# repository root: the figure and report name the files as given here).
"$bin" map problems/sepang-buildable.json --design results/sepang-buildable/result.json \
  --design problems/sepang-table6.json --units data/sepang-units.csv --wide \
  --out results/sepang-buildable/map.svg > results/sepang-buildable/map.md 2> /dev/null
# The illustrative estate as a GIS layer (data/sepang-plantation.geojson, invented): P(GO) of each
# block for the same two designs, as GeoJSON (suffixes _1 optimum, _2 Table 6) and as the map page.
mkdir -p results/sepang-plantation
"$bin" map problems/sepang-buildable.json --design results/sepang-buildable/result.json \
  --design problems/sepang-table6.json --units data/sepang-plantation.geojson --unit-field block --wide \
  --out results/sepang-plantation/p-go.geojson > results/sepang-plantation/map.md 2> /dev/null
"$bin" map problems/sepang-buildable.json --design results/sepang-buildable/result.json \
  --design problems/sepang-table6.json --units data/sepang-plantation.geojson --unit-field block \
  --out results/sepang-plantation/map.html > /dev/null 2> /dev/null
# Design for a place: the payload and the efficiency that go on 90 % of the illustrative estate
# (solve --out: report, result.json, map.html, plantation.svg), and the payload-coverage front.
for p in sepang-plantation-payload sepang-plantation-buildable; do
  "$bin" solve "problems/$p.json" --quiet --out "results/$p" > /dev/null
done
"$bin" plot coverage problems/sepang-plantation-payload.json --out results/sepang-plantation-payload/coverage.json > /dev/null
"$bin" plot coverage problems/sepang-plantation-buildable.json --out results/sepang-plantation-buildable/coverage.svg > /dev/null
"$bin" plot coverage problems/sepang-plantation-buildable.json --out results/sepang-plantation-buildable/coverage.json > /dev/null
# A screenshot of each kind of HTML report, in headless Chromium (Debian's `chromium`), for
# readers of the repository; tests/it/html.rs checks the pages themselves.
chromium=${TRACKOPT_CHROMIUM:-chromium}
command -v "$chromium" >/dev/null || { echo "make-results.sh: no chromium for the screenshots (apt-get install chromium)" >&2; exit 1; }
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
mkdir -p results/screenshots
shot() {
  "$chromium" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking \
    --disable-component-update --disable-sync --hide-scrollbars --user-data-dir="$profile" \
    --window-size=1100,1800 --screenshot="results/screenshots/$2" "file://$PWD/$1" 2> /dev/null
}
shot results/sepang-buildable/report.html solve.png
shot results/sepang-robust/report.html solve-reliability.png
shot results/sepang-plantation-payload/report.html solve-place.png
shot results/sepang-buildable/sensitivity.html sensitivity.png
shot results/kubota-rc20p-calibrate/report.html calibrate.png
shot results/reproduction.html reproduce.png
shot results/sepang-plantation/map.html map-page.png
echo "results/ regenerated"
