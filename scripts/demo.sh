#!/usr/bin/env bash
# The README demo: installs the dependencies, builds, runs the pipeline on the sample shoot in
# data-samples/suzanne with its known cameras and mesh, relights it under data-samples/lights.json
# and evaluates both relighting methods against the path-traced truth.
#   scripts/demo.sh [WORKSPACE]      (default: ./workspace-demo)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WS="$(realpath -m "${1:-workspace-demo}")"
SAMPLE="$ROOT/data-samples/suzanne"
RELUME="$ROOT/build/bin/relume"

"$ROOT/scripts/install-deps.sh"
"$ROOT/scripts/build.sh"

echo "== relume run: sfm (imported cameras), mesh (imported), separate, fit, bake, relight"
"$RELUME" run "$SAMPLE/shoot" --workspace "$WS" \
  --import-cameras "$SAMPLE/truth/cameras.json" \
  --import-mesh "$SAMPLE/truth/mesh.obj" \
  --lights "$ROOT/data-samples/lights.json"

"$RELUME" validate "$WS/bundle"

for method in ibr fitted; do
  echo "== relume evaluate --method $method"
  "$RELUME" evaluate --bundle "$WS/bundle" --truth "$SAMPLE/truth" \
    --out "$WS/evaluate-$method" --method "$method"
done

echo "== relume report (held-out photos predicted, coverage, fit maps)"
"$RELUME" report "$WS"

echo
echo "Report:         $WS/report/index.html  (open in any browser, offline)"
echo "Bundle:         $WS/bundle  (manifest.json lists every file)"
echo "Relit images:   $WS/relight/  (<view>_<light>.exr linear, .png sRGB)"
for method in ibr fitted; do
  echo "Metrics ($method): $WS/evaluate-$method/metrics.json  (renders beside it)"
done
