#!/usr/bin/env bash
# Makes tests/data/tiny-exchange.h5 again: the integration tests' tiny case (162 nodes, a 24^3 box) with its
# first 20 steps recorded, by the build in CAPSIM_BUILD_DIR (default build/). The test
# integration:stored_recording drives the current membrane and fluid against it.
#   tests/data/make_recordings.sh
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
{
    cat "$root/tests/integration/cases/tiny.toml"
    printf '\n[case]\nname = "tiny-recorded"\n\n[record]\nfirst = 20\nevery = 0\n'
} >"$work/tiny.toml"
# kt_end = 0.3 gives 288 steps; only the first 20 are recorded.
CAPSIM_NO_BUILD=1 CAPSIM_RUNS_DIR="$work/runs" "$root/capsim" run "$work/tiny.toml" >"$work/run.log" 2>&1 ||
    { cat "$work/run.log"; exit 1; }
cp "$work"/runs/*/exchange.h5 "$here/tiny-exchange.h5"
echo "wrote $here/tiny-exchange.h5 ($(du -h "$here/tiny-exchange.h5" | cut -f1))"
