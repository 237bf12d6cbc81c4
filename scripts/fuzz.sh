#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang with ASan and UBSan) and runs each until it has
# made RUNS executions or spent SECONDS, whichever comes first; a crash, sanitizer report,
# timeout or out-of-memory stops that target and leaves its input in build/fuzz/artifacts/.
# Usage: scripts/fuzz.sh [--runs N] [--seconds S] [--jobs J] [TARGET...]
#   defaults: 1000000 runs, 1800 s, 2 targets at a time, all of
#   scene fis mesh calibration image panorama. Figures: docs/reliability.md.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
runs=1000000 seconds=1800 jobs=2
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) runs=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    -h|--help) sed -n 2,8p "$0"; exit 0 ;;
    *) targets+=("$1"); shift ;;
  esac
done
[ ${#targets[@]} -gt 0 ] || targets=(scene fis mesh calibration image panorama)

bash scripts/setup.sh
for p in clang libfuzzer-14-dev; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "$p" >/dev/null
  fi
done
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz

b=build/fuzz
# Seed corpora: the repository's own files, each behind the format byte its target reads
# first, and small generated images, meshes and calibrations (fuzz/make_seeds.cpp).
rm -rf "$b/seeds"
"$b/fuzz/fuzz_make_seeds" "$b/seeds"
mkdir -p "$b/seeds/scene" "$b/seeds/fis"
for f in $(find scenes tests/data -name '*.toml'); do cp "$f" "$b/seeds/scene/$(echo "$f" | tr / _)"; done
seed_fis() { { printf "\\$(printf '%03o' "$1")"; cat "$2"; } > "$b/seeds/fis/$(basename "$2")"; }
for f in fis/*.fll tests/data/fuzzy/*.fll; do seed_fis 0 "$f"; done
for f in tests/data/fuzzy/*.fis; do seed_fis 1 "$f"; done
for f in tests/data/fuzzy/*.fcl; do seed_fis 2 "$f"; done
[ -f data/photos/left_intrinsics.yml ] &&
  { printf '\000'; cat data/photos/left_intrinsics.yml; } > "$b/seeds/calibration/left_intrinsics.yml"

# LeakSanitizer stays on; only third-party allocations that live for the process are listed.
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$here/tests/sanitizers/lsan.supp:print_suppressions=0"

run_target() {
  local t=$1 corpus="$b/corpus/$1" art="$b/artifacts/$1/" log="$b/logs/$1.log"
  mkdir -p "$corpus" "$art" "$b/logs"
  local start=$SECONDS rc=0
  "$b/fuzz/fuzz_$t" -runs="$runs" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="$art" "$corpus" "$b/seeds/$t" >"$log" 2>&1 || rc=$?
  local execs
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  printf '%-12s %s  executions %-9s  seconds %-5s  corpus %-5s  %s\n' "$t" \
    "$([ $rc -eq 0 ] && echo "ok  " || echo "FAIL")" "$execs" "$((SECONDS - start))" \
    "$(ls "$corpus" | wc -l)" "$log"
  return $rc
}

status=0
pids=()
for t in "${targets[@]}"; do
  run_target "$t" &
  pids+=($!)
  if [ ${#pids[@]} -ge "$jobs" ]; then
    wait "${pids[0]}" || status=1
    pids=("${pids[@]:1}")
  fi
done
for p in "${pids[@]}"; do wait "$p" || status=1; done
exit $status
