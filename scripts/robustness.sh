#!/usr/bin/env bash
# Issue 9's robustness check: every problem of the set (tests/problems/*.json and
# problems/sepang-max-te.json, problems/sepang-buildable.json) solved with seeds 1-40 against an independent grid + COBYLA
# optimum (tests/oracle), plus the exhaustive search once; writes results/robustness.md.
#   scripts/robustness.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --release --quiet --example robustness -- results/robustness.md
echo "results/robustness.md written"
