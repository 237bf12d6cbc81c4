#!/usr/bin/env bash
# Installs everything fss needs on Debian 12 (as root), then fetches the real test data
# (CGAL meshes, OpenCV sample photos, Blender HDR panoramas) from Debian packages into
# the git-ignored folder data/. Safe to run again: it only installs what is missing.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)

pkgs=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  # GL: loader, headless EGL, Mesa's llvmpipe for machines without a GPU, GLFW windows, GLM
  libepoxy-dev libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri libgbm1 libglfw3-dev libglm-dev
  # fss live: the panel (Dear ImGui with its GLFW and OpenGL backends); windows in tests (Xvfb)
  libimgui-dev xvfb xauth
  # fuzzy inference, meshes, images, vision
  libfuzzylite-dev libassimp-dev libstb-dev libjpeg-dev libpng-dev libopencv-dev libopencv-contrib-dev
  # reference renderer, parallelism, simplification, fitting
  libembree-dev libtbb-dev libmeshoptimizer-dev libnlopt-cxx-dev
  # convex hulls of the casters (the parts' frusta and the receiver's shadow region)
  libqhull-dev
  # scene files, command line, logging, tests, benchmarks
  libtomlplusplus-dev libcli11-dev libspdlog-dev libfmt-dev libgtest-dev libgmock-dev libbenchmark-dev
  # plots
  gnuplot-nox
  # real test data
  libcgal-demo opencv-doc blender-data
)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

"$here/scripts/fetch-data.sh"
