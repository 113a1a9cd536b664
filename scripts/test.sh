#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the whole test suite.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

"$ROOT/scripts/install-deps.sh"
"$ROOT/scripts/build.sh"
# The Khronos glTF validator (npm) for export_test; without npm that check is skipped.
if command -v npm >/dev/null 2>&1 && [ ! -d "$ROOT/build/node_modules/gltf-validator" ]; then
  npm install --silent --no-save --no-audit --no-fund --prefix "$ROOT/build" gltf-validator \
    || echo "test.sh: gltf-validator could not be installed; export_test skips validation"
fi
cd "$ROOT/build"
ctest --output-on-failure -j2

# Then the same suite built with AddressSanitizer + UndefinedBehaviorSanitizer (the asan preset,
# build-asan/; README "Reliability"). RELUME_ASAN=0 skips it.
if [[ "${RELUME_ASAN:-1}" != 0 ]]; then
  cd "$ROOT"
  cmake --preset asan >/dev/null
  cmake --build build-asan -j "$(nproc)"
  ctest --preset asan -j2
fi
