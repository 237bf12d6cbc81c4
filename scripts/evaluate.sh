#!/bin/sh
# Reproduces docs/evaluation.md: fits fis/fitted.fll to the reference on a training subset
# of scenes/eval, then measures every technique on the whole suite.
#   scripts/evaluate.sh [BUILD_DIR]      (default build/default; out/eval holds the results)
# References are cached in out/eval/cache: a re-run with unchanged scenes reuses them.
set -eu
cd "$(dirname "$0")/.."
FSS="${1:-build/default}/fss"
OUT=out/eval
mkdir -p "$OUT" docs/img
TRAIN="scenes/eval/sphere_small_light.toml scenes/eval/sphere_wide_light.toml scenes/eval/box_contact.toml scenes/eval/bunny.toml"
HELD="scenes/eval/elephant.toml scenes/eval/armadillo.toml scenes/eval/two_objects.toml"
"$FSS" fis fit $TRAIN --held-out $HELD --cache "$OUT/cache" --max-evals 300 -o fis/fitted.fll | tee "$OUT/fit.txt"
"$FSS" eval scenes/eval/*.toml -o "$OUT" \
  --techniques hard,pcf,pcss,sampled:16,sampled:64,fuzzy:16,fuzzy:16@fis/fitted.fll
# Small copies of the plots and a few heat maps for the docs.
for f in "$OUT"/*-quality-time.png; do cp "$f" "docs/img/eval-$(basename "$f")"; done
for t in pcss sampled_16 fuzzy_16 fuzzy_16_fis_fitted.fll; do
  cp "$OUT/bunny-$t-error.png" "docs/img/eval-bunny-$t-error.png"
done

scripts/update-evaluation-doc.sh
echo "results: $OUT/results.md, $OUT/fit.txt, docs/evaluation.md"
