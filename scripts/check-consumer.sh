#!/usr/bin/env bash
# Builds examples/consumer against fss the two ways an integrator would, and runs it:
#   1. cmake --install of the already-built tree into a temporary prefix, then
#      find_package(fss COMPONENTS core) with CMAKE_PREFIX_PATH;
#   2. the same program compiled by hand with pkg-config's flags for fss-core;
#   3. add_subdirectory of this source tree, with FSS_BUILD_SHARED=ON (the shared libraries).
# Each consumer renders scenes/sphere_over_plane.toml to a PNG, and must not link OpenCV,
# Embree or NLopt (the core's walls). Usage: scripts/check-consumer.sh [BUILD_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build/default}
work=$(mktemp -d /tmp/fss-consumer.XXXXXX)
trap 'rm -rf "$work"' EXIT
scene=$here/scenes/sphere_over_plane.toml

check_binary() {  # $1 binary, $2 label
  local bin=$1 label=$2
  "$bin" "$scene" "$work/$label.png" >/dev/null
  python3 - "$work/$label.png" <<'PY'
import struct, sys
data = open(sys.argv[1], 'rb').read()
assert data[:8] == b'\x89PNG\r\n\x1a\n', 'not a PNG'
w, h = struct.unpack('>II', data[16:24])
assert (w, h) == (480, 360), (w, h)  # the scene's [render] size
PY
  # Neither the dynamic section nor the static link may bring in a tool's dependency. (The
  # outputs are captured first: `cmd | grep -q` under pipefail fails when grep stops early.)
  local libs symbols
  libs=$(ldd "$bin")
  symbols=$(nm -C "$bin")
  if grep -Ei 'opencv|embree|nlopt' <<<"$libs"; then
    echo "check-consumer: $label links a tool dependency" >&2; exit 1
  fi
  if grep -Eq ' (cv::|rtc[A-Z]|nlopt)' <<<"$symbols"; then
    echo "check-consumer: $label contains OpenCV, Embree or NLopt symbols" >&2; exit 1
  fi
  echo "check-consumer: $label rendered $work/$label.png; links no OpenCV, Embree or NLopt"
}

echo "check-consumer: installing $build into $work/prefix"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
test -f "$work/prefix/lib/cmake/fss/fssConfig.cmake"
test -f "$work/prefix/lib/pkgconfig/fss-core.pc"
test -f "$work/prefix/share/fss/fis/paper.fll"
test -x "$work/prefix/bin/fss"
"$work/prefix/bin/fss" --version

cmake -S "$here/examples/consumer" -B "$work/installed" -G Ninja \
      -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/installed" >/dev/null
check_binary "$work/installed/fss_consumer" find_package

# All four components resolve from the install tree too.
mkdir -p "$work/all"
cat >"$work/all/CMakeLists.txt" <<'CM'
cmake_minimum_required(VERSION 3.25)
project(fss_all LANGUAGES CXX)
find_package(fss REQUIRED COMPONENTS core ar tools)
foreach(t core outputs ar tools)
  if(NOT TARGET fss::${t})
    message(FATAL_ERROR "fss::${t} missing")
  endif()
endforeach()
CM
cmake -S "$work/all" -B "$work/all/build" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
echo "check-consumer: find_package(fss COMPONENTS core ar tools) imports fss::core, outputs, ar, tools"

# pkg-config: the static core needs its private dependencies (--static).
PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" pkg-config --exists fss-core
c++ -O1 -o "$work/pkgconfig_consumer" "$here/examples/consumer/main.cpp" \
    $(PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" pkg-config --cflags fss-core) \
    $(PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" pkg-config --static --libs fss-core)
check_binary "$work/pkgconfig_consumer" pkg-config

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S "$here/examples/consumer" -B "$work/subdir" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DFSS_CONSUMER_SOURCE="$here" -DFSS_BUILD_SHARED=ON "${launcher[@]}" >/dev/null
cmake --build "$work/subdir" --target fss_consumer >/dev/null
grep -q 'libfss_core\.so' <<<"$(ldd "$work/subdir/fss_consumer")" ||
  { echo "check-consumer: the add_subdirectory consumer does not use libfss_core.so" >&2; exit 1; }
check_binary "$work/subdir/fss_consumer" add_subdirectory
