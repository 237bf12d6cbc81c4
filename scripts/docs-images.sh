#!/bin/sh
# Re-renders the pictures of README.md and docs/ with the current defaults (fss built in
# BUILD_DIR, default build/default; the data of scripts/setup.sh in data/). Composite figures
# are put together with gnuplot (pngcairo), which fss already uses for its plots.
#   scripts/docs-images.sh [BUILD_DIR]
# Not re-rendered here: docs/img/eval-* (scripts/evaluate.sh) and docs/img/viewer-xvfb.png (a
# screenshot of the interactive viewer under Xvfb).
set -eu
cd "$(dirname "$0")/.."
FSS="${1:-build/default}/fss"
IMG=docs/img
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

# montage OUT COLS TILE_W TILE_H FILE...: the files in a grid of COLS columns, each scaled into
# a TILE_W x TILE_H tile. A FILE written as PATH@X0,Y0,X1,Y1 is cropped to that pixel box first
# (origin top left).
montage() {
  out=$1 cols=$2 tw=$3 th=$4
  shift 4
  n=$#
  rows=$(( (n + cols - 1) / cols ))
  gp="$TMP/montage.gp"
  {
    echo "set terminal pngcairo size $((cols * tw)),$((rows * th))"
    echo "set output '$out.tmp.png'"
    echo "set multiplot layout $rows,$cols margins 0,1,0,1 spacing 0,0"
    echo "unset border; unset tics; unset key; unset colorbox; set size ratio -1"
    for f in "$@"; do
      case "$f" in
        *@*)
          path=${f%@*} box=${f#*@}
          x0=$(echo "$box" | cut -d, -f1) y0=$(echo "$box" | cut -d, -f2)
          x1=$(echo "$box" | cut -d, -f3) y1=$(echo "$box" | cut -d, -f4)
          h=$(file "$path" | sed -n 's/.* [0-9]* x \([0-9]*\).*/\1/p')
          echo "set xrange [$x0:$x1]; set yrange [$((h - y1)):$((h - y0))]"
          echo "plot '$path' binary filetype=png with rgbimage"
          echo "set autoscale xy" ;;
        *)
          echo "set autoscale xy"
          echo "plot '$f' binary filetype=png with rgbimage" ;;
      esac
    done
    echo "unset multiplot"
  } > "$gp"
  gnuplot "$gp"
  mv "$out.tmp.png" "$out"
}

# The demo (README): the bunny on OpenCV's table photo.
"$FSS" demo -o "$IMG/demo.png"

# The paper's system against the default, and the reference (README, docs/fuzzy-system.md).
S=scenes/eval/analytic_box_contact.toml
"$FSS" render "$S" --fis paper -o "$TMP/paper.png"
"$FSS" render "$S" -o "$TMP/default.png"
"$FSS" render "$S" --technique reference -o "$TMP/reference.png"
montage "$IMG/fuzzy-paper-vs-default.png" 3 320 240 "$TMP/paper.png" "$TMP/default.png" "$TMP/reference.png"

# The systems themselves (docs/fuzzy-system.md).
"$FSS" fis plot paper -o "$IMG/fis-paper.png"
"$FSS" fis plot smooth-16 -o "$IMG/fis-smooth-16.png"

# The techniques on the sphere over the plane, with their region AOVs (docs/rendering.md).
S=scenes/sphere_over_plane.toml
for t in hard sampled "fuzzy --fis paper" fuzzy; do
  name=$(echo "$t" | tr -d ' -')
  # shellcheck disable=SC2086
  "$FSS" render "$S" --technique $t --parts 16 -o "$TMP/sphere-$name.png" --aov region="$TMP/region-$name.png"
done
montage "$IMG/sphere-techniques.png" 4 300 225 \
  "$TMP/sphere-hard.png" "$TMP/sphere-sampled.png" "$TMP/sphere-fuzzyfispaper.png" "$TMP/sphere-fuzzy.png" \
  "$TMP/region-hard.png" "$TMP/region-sampled.png" "$TMP/region-fuzzyfispaper.png" "$TMP/region-fuzzy.png"

# Panorama lighting (docs/lighting.md), shadows on real depth (docs/depth.md), AR (docs/ar.md).
"$FSS" render scenes/staging/city.toml -o "$IMG/staging-city.png"
"$FSS" render scenes/depth/aloe.toml -o "$IMG/depth-aloe.png" --aov region="$IMG/depth-aloe-region.png"
montage "$IMG/depth-aloe-detail.png" 1 400 225 "$IMG/depth-aloe.png@105,355,400,521"
"$FSS" render scenes/depth/aloe_ball.toml -o "$TMP/ball.png" --aov region="$TMP/ball-region.png"
montage "$IMG/depth-aloe-ball.png" 2 641 555 "$TMP/ball.png" "$TMP/ball-region.png"
"$FSS" ar scenes/ar/bunny_left01.toml --image data/photos/left03.jpg -o "$IMG/ar-left03.png"
"$FSS" ar scenes/ar/bunny_left01.toml --image data/photos/left12.jpg -o "$IMG/ar-left12.png"
"$FSS" ar scenes/ar/bunny_left01.toml -o "$IMG/ar-env-city.png" --env data/hdri/city.exr
# fss live under Xvfb (docs/live.md): the synthetic board clip, the bunny placed by a scripted
# click, the panel beside the picture.
"$FSS" ar synth-video -o "$TMP/board.mp4" --intrinsics-out "$TMP/board.yml" --frames 30 --still 30 >/dev/null
echo "10 click 330 290" > "$TMP/events.txt"
xvfb-run -a -s "-screen 0 1280x1024x24" "$FSS" live scenes/ar/bunny_video.toml --video "$TMP/board.mp4" \
  --intrinsics "$TMP/board.yml" --frames 24 --events "$TMP/events.txt" --screenshot "$IMG/live-xvfb.png" >/dev/null
echo "re-rendered into $IMG/"
