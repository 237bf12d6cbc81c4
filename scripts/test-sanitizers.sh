#!/usr/bin/env bash
# Builds the whole suite with AddressSanitizer and UndefinedBehaviorSanitizer (the "sanitize"
# preset: gcc, -O1, any UBSan report fails) and runs it under ctest. LeakSanitizer stays on;
# tests/sanitizers/lsan.supp lists the only leaks let through (Mesa's and LLVM's, made when a
# GL context is created) and why. Part of CI (.ci/run). Details: docs/reliability.md.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
bash scripts/setup.sh
cmake --preset sanitize >/dev/null
cmake --build --preset sanitize
ctest --preset sanitize
