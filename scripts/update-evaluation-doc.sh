#!/bin/sh
# Puts out/eval/results.md, out/eval/fit.txt and out/eval-analytic/results.md between the
# markers of docs/evaluation.md (called by scripts/evaluate.sh).
set -eu
cd "$(dirname "$0")/.."
DOC=docs/evaluation.md
TMP="$DOC.tmp.$$"
# The analytic scenes' per-technique tables, pivoted from results.csv.
A=out/eval-analytic/results.csv
HELD="sphere_wide_light box_floating"
TABLES="$DOC.tables.$$"
pivot() { awk -F, -v held="$HELD" -f scripts/pivot-results.awk "$@" "$A"; }
{
  echo "**Receiver penumbra RMSE** (the shadow on the ground; the last column: the default with"
  echo "16 parts against averaging 64 maps):"
  echo
  pivot -v col=10 -v ratio_num=fuzzy:16 -v ratio_den=sampled:64
  echo
  echo "The default with 4 parts against averaging 16 maps, receiver penumbra RMSE:"
  echo
  pivot -v col=10 -v only="sampled:4 sampled:16 fuzzy:4 fuzzy:4@paper" -v ratio_num=fuzzy:4 -v ratio_den=sampled:16
  echo
  echo "**Object penumbra RMSE** (the objects' own pixels: self-shadowing, terminators):"
  echo
  pivot -v col=12
  echo
  echo "**Largest error 2 pixels or more away from the reference's penumbra, on the receiver**"
  echo "(lit must stay lit and umbra umbra):"
  echo
  pivot -v col=16 -v fmt=%.3f
  echo
  echo "**GPU ms, shadow + main pass** (median of 7 frames, llvmpipe; the last column: the default"
  echo "with 16 parts over averaging 64 maps):"
  echo
  pivot -v col=8 -v fmt=%.1f -v ratio_num=fuzzy:16 -v ratio_den=sampled:64
  echo
  echo "The default with 4 parts against averaging 16 maps, GPU ms, shadow + main pass:"
  echo
  pivot -v col=8 -v fmt=%.1f -v only="sampled:4 sampled:16 fuzzy:4 fuzzy:4@paper" -v ratio_num=fuzzy:4 -v ratio_den=sampled:16
} > "$TABLES"
MESH="$DOC.mesh.$$"
{
  echo "**Receiver penumbra RMSE:**"
  echo
  awk -F, -v col=10 -v ratio_num=fuzzy:16 -v ratio_den=sampled:64 -f scripts/pivot-results.awk out/eval/results.csv
  echo
  echo "**Penumbra RMSE over every receiving pixel** (objects included):"
  echo
  awk -F, -v col=5 -f scripts/pivot-results.awk out/eval/results.csv
  echo
  echo "**GPU ms, shadow + main pass** (median of 20 frames, llvmpipe):"
  echo
  awk -F, -v col=8 -v fmt=%.0f -v ratio_num=fuzzy:16 -v ratio_den=sampled:64 -f scripts/pivot-results.awk out/eval/results.csv
} > "$MESH"
awk -v results=out/eval/results.md -v fit=out/eval/fit.txt -v analytic=out/eval-analytic/results.md -v tables="$TABLES" -v mesh="$MESH" '
  /<!-- results:begin -->/ { print; while ((getline l < results) > 0) if (l !~ /^# /) print l; skip = 1; next }
  /<!-- results:end -->/ { skip = 0 }
  /<!-- fit:begin -->/ { print; print "```"; while ((getline l < fit) > 0) print l; print "```"; skip = 1; next }
  /<!-- fit:end -->/ { skip = 0 }
  /<!-- analytic:begin -->/ { print; while ((getline l < analytic) > 0) if (l !~ /^# /) print l; skip = 1; next }
  /<!-- analytic:end -->/ { skip = 0 }
  /<!-- analytic-tables:begin -->/ { print; while ((getline l < tables) > 0) print l; skip = 1; next }
  /<!-- analytic-tables:end -->/ { skip = 0 }
  /<!-- mesh-tables:begin -->/ { print; while ((getline l < mesh) > 0) print l; skip = 1; next }
  /<!-- mesh-tables:end -->/ { skip = 0 }
  !skip { print }' "$DOC" > "$TMP"
mv "$TMP" "$DOC"
rm -f "$TABLES" "$MESH"
