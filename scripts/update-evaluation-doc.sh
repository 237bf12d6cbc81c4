#!/bin/sh
# Puts out/eval/results.md, out/eval/fit.txt and out/eval-analytic/results.md between the
# markers of docs/evaluation.md (called by scripts/evaluate.sh).
set -eu
cd "$(dirname "$0")/.."
DOC=docs/evaluation.md
TMP="$DOC.tmp.$$"
awk -v results=out/eval/results.md -v fit=out/eval/fit.txt -v analytic=out/eval-analytic/results.md '
  /<!-- results:begin -->/ { print; while ((getline l < results) > 0) if (l !~ /^# /) print l; skip = 1; next }
  /<!-- results:end -->/ { skip = 0 }
  /<!-- fit:begin -->/ { print; print "```"; while ((getline l < fit) > 0) print l; print "```"; skip = 1; next }
  /<!-- fit:end -->/ { skip = 0 }
  /<!-- analytic:begin -->/ { print; while ((getline l < analytic) > 0) if (l !~ /^# /) print l; skip = 1; next }
  /<!-- analytic:end -->/ { skip = 0 }
  !skip { print }' "$DOC" > "$TMP"
mv "$TMP" "$DOC"
