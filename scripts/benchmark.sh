#!/usr/bin/env bash
# Reproduces docs/benchmarks.md: builds fss, runs `fss bench` (the paper's Table 1) into
# out/bench/, and replaces the table between the bench markers in docs/benchmarks.md with the
# new bench.md. Arguments go to `fss bench` (e.g. --frames 50, --scale-counts 0.1).
#
#   scripts/benchmark.sh                 # the run docs/benchmarks.md shows
#   scripts/benchmark.sh --width 1280 --height 720 --frames 20 --warmup 5   # paper settings
#   FSS_BUILD_DIR=build/x scripts/benchmark.sh
#   FSS_BENCH_NO_DOCS=1 scripts/benchmark.sh ...   # leave docs/benchmarks.md alone
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${FSS_BUILD_DIR:-$here/build/bench}
out=${FSS_BENCH_OUT:-$here/out/bench}
jobs=${FSS_JOBS:-2}

if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
fi
ninja -C "$build" -j"$jobs" fss >/dev/null

# The defaults of this script are the run docs/benchmarks.md shows; any argument given
# later overrides them (CLI11 keeps the last value).
"$build/fss" bench -o "$out" "$@"

if [ -z "${FSS_BENCH_NO_DOCS:-}" ]; then
  doc="$here/docs/benchmarks.md"
  tmp="$doc.tmp.$$"
  # Everything of bench.md but its title goes between the markers.
  awk -v table="$out/bench.md" '
    /<!-- bench:begin -->/ { print; while ((getline l < table) > 0) if (l !~ /^# /) print l; skip = 1; next }
    /<!-- bench:end -->/ { skip = 0 }
    !skip { print }
  ' "$doc" >"$tmp"
  mv "$tmp" "$doc"
  echo "updated $doc"
fi
