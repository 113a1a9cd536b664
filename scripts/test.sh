#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the whole test suite.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

"$ROOT/scripts/install-deps.sh"
"$ROOT/scripts/build.sh"
# npm modules for the tests: the Khronos glTF validator (export_test) and playwright-core,
# which drives Debian's chromium for report_test. Installed together: `npm install --no-save`
# removes modules it was not given. Without npm those checks are skipped.
NODE_MODULES="$ROOT/build/node_modules"
if command -v npm >/dev/null 2>&1 &&
   { [ ! -d "$NODE_MODULES/gltf-validator" ] || [ ! -d "$NODE_MODULES/playwright-core" ]; }; then
  npm install --silent --no-save --no-audit --no-fund --prefix "$ROOT/build" \
    gltf-validator playwright-core \
    || echo "test.sh: npm modules could not be installed; export_test and report_test skip those checks"
fi
cd "$ROOT/build"
ctest --output-on-failure -j2

# Then, with RELUME_ASAN=1, the same suite built with AddressSanitizer + UndefinedBehaviorSanitizer
# (the asan preset, build-asan/; README "Reliability"). Off by default: it has not yet passed
# on the whole merged suite (mesh, export and report tests included).
if [[ "${RELUME_ASAN:-0}" != 0 ]]; then
  cd "$ROOT"
  cmake --preset asan >/dev/null
  cmake --build build-asan -j "$(nproc)"
  ctest --preset asan -j2
fi
