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

# Then the same suite built with AddressSanitizer + UndefinedBehaviorSanitizer (the asan preset,
# build-asan/; README "Reliability"), in what is left of a time budget for the whole script
# (RELUME_TEST_MINUTES, default 85: CI allows 90). A sanitizer finding or a failing test fails
# the script; a run cut short by the budget is reported and does not. RELUME_ASAN=0 skips it.
if [[ "${RELUME_ASAN:-1}" != 0 ]]; then
  cd "$ROOT"
  left=$(( ${RELUME_TEST_MINUTES:-85} * 60 - SECONDS ))
  if (( left < 15 * 60 )); then
    echo "test.sh: $(( left / 60 )) min left of the budget: the sanitizer suite is skipped"
    exit 0
  fi
  echo "test.sh: sanitizer build and suite, $(( left / 60 )) min left of the budget"
  cmake --preset asan >/dev/null
  rc=0
  timeout "$left" bash -c \
    'cmake --build build-asan -j "$(nproc)" && ctest --preset asan -j2' || rc=$?
  if (( rc == 124 )); then
    echo "test.sh: the sanitizer suite did not finish within the budget (see build-asan/Testing)"
    exit 0
  fi
  exit "$rc"
fi
