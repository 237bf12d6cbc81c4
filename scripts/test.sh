#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite (GoogleTest under ctest,
# headless on Mesa's llvmpipe when there is no GPU), then builds examples/consumer against
# the install tree and through add_subdirectory and runs it (scripts/check-consumer.sh).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
bash scripts/setup.sh
cmake --preset default >/dev/null
cmake --build --preset default
ctest --preset default
bash scripts/check-consumer.sh build/default
