#!/bin/sh
# Reproduces docs/evaluation.md: fits fis/fitted.fll (the paper's structure) to the reference
# on a training subset of the mesh suite, fits the default systems fis/smooth-16.fll and
# fis/smooth-4.fll on the analytic training scenes, measures every technique on the mesh suite,
# then on the analytic scenes (scenes/eval/analytic_*.toml: 2048² maps, so that the penumbra
# error is the technique's).
#   scripts/evaluate.sh [BUILD_DIR]      (default build/default; out/eval and out/eval-analytic
#                                          hold the results)
# References are cached in out/eval/cache and out/eval-analytic/cache: a re-run with unchanged
# scenes reuses them. Fits minimise the receiver's penumbra RMSE (fss fis fit).
set -eu
cd "$(dirname "$0")/.."
BUILD="${1:-build/default}"
FSS="$BUILD/fss"
OUT=out/eval
mkdir -p "$OUT" docs/img
TRAIN="scenes/eval/sphere_small_light.toml scenes/eval/sphere_wide_light.toml scenes/eval/box_contact.toml scenes/eval/bunny.toml"
HELD="scenes/eval/elephant.toml scenes/eval/armadillo.toml scenes/eval/two_objects.toml"
# The analytic scenes' split (each file says its role too): the default systems are fitted on
# the first three, the last two are held out.
ANALYTIC_TRAIN="scenes/eval/analytic_sphere_small_light.toml scenes/eval/analytic_box_contact.toml scenes/eval/analytic_overlap.toml"
ANALYTIC_HELD="scenes/eval/analytic_sphere_wide_light.toml scenes/eval/analytic_box_floating.toml"
"$FSS" fis fit $TRAIN --held-out $HELD --cache "$OUT/cache" --max-evals 300 -o fis/fitted.fll | tee "$OUT/fit.txt"
for n in 16 4; do
  "$FSS" fis fit $ANALYTIC_TRAIN --held-out $ANALYTIC_HELD --start fis/smooth-visibility.fll \
    --parts $n --cache "$OUT-analytic/cache" --max-evals 200 -o "$OUT/smooth-$n.fll" | tee "$OUT/fit-smooth-$n.txt"
  # The shipped file keeps its own header (why it is the default) above the fit's.
  { sed -n '/^# Fitted by/q;p' "fis/smooth-$n.fll"; sed 's/^Engine: .*/Engine: smooth_'$n'/' "$OUT/smooth-$n.fll"; } \
    > "$OUT/smooth-$n.fll.new" && mv "$OUT/smooth-$n.fll.new" "fis/smooth-$n.fll"
done
# The shipped systems are embedded in the binary: build it again, so that the evaluations
# below measure the systems just fitted.
cmake --build "$BUILD" --target fss
"$FSS" eval $TRAIN $HELD -o "$OUT" \
  --techniques hard,pcf,pcss,sampled:16,sampled:64,fuzzy:16,fuzzy:16@paper,fuzzy:16@fis/fitted.fll
# Small copies of the plots and a few heat maps for the docs.
for f in "$OUT"/*-quality-time.png; do cp "$f" "docs/img/eval-$(basename "$f")"; done
for t in pcss sampled_16 fuzzy_16 fuzzy_16_paper fuzzy_16_fis_fitted.fll; do
  cp "$OUT/bunny-$t-error.png" "docs/img/eval-bunny-$t-error.png"
done
# Analytic scenes, with the reference's own noise (a second reference, another seed). GPU
# times are medians of 7 frames: 64 maps of 2048² take about a second a frame on llvmpipe.
"$FSS" eval $ANALYTIC_TRAIN $ANALYTIC_HELD -o "$OUT-analytic" --frames 7 --reference-noise \
  --techniques hard,pcss,sampled:4,sampled:16,sampled:64,fuzzy:4,fuzzy:16,fuzzy:4@paper,fuzzy:16@paper,fuzzy:16@fis/fitted.fll

# The analytic scene where one blocker search for the whole light fails, for the docs.
cp "$OUT-analytic/analytic_overlap-quality-time.png" docs/img/eval-analytic_overlap-quality-time.png
scripts/update-evaluation-doc.sh
echo "results: $OUT/results.md, $OUT/fit.txt, $OUT-analytic/results.md, docs/evaluation.md"
