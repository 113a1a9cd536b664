#!/usr/bin/env bash
# Measures (asserts nothing): runs every stage of the pipeline with --force on a synthetic
# dataset with known cameras and mesh, then `relume evaluate` for both relighting methods,
# and prints each step's wall time and peak memory.
#   scripts/benchmark.sh [DATASET] [WORKSPACE]
#     DATASET    a folder with shoot/ and truth/ (default: ../shared/datasets/suzanne_dielectric
#                beside the checkout, i.e. /work/shared/datasets/suzanne_dielectric here)
#     WORKSPACE  default: a fresh temporary folder, removed at the end unless KEEP=1
#   LIGHTS=FILE  light file for the relight stage (default: data-samples/lights.json)
# Stage times and peak memory come from WS/<stage>/record.json ("seconds", "peak_memory_mib";
# the bake stage's record is WS/bundle/record.json); "wall" is the whole stage process as seen
# from outside (start-up and up-to-date hashing included). Evaluate's peak memory comes from
# /usr/bin/time -v when it is installed.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DATASET="$(realpath -m "${1:-$ROOT/../shared/datasets/suzanne_dielectric}")"
LIGHTS="$(realpath -m "${LIGHTS:-$ROOT/data-samples/lights.json}")"
RELUME="$ROOT/build/bin/relume"

for need in "$DATASET/shoot/shoot.json" "$DATASET/truth/cameras.json" "$DATASET/truth/mesh.obj" \
            "$LIGHTS"; do
  [[ -e "$need" ]] || { echo "benchmark: $need not found" >&2; exit 1; }
done
if [[ $# -ge 2 ]]; then
  WS="$(realpath -m "$2")"
else
  WS="$(mktemp -d "${TMPDIR:-/tmp}/relume-bench.XXXXXX")"
  [[ "${KEEP:-0}" == 1 ]] || trap 'rm -rf "$WS"' EXIT
fi

"$ROOT/scripts/build.sh" >/dev/null

now() { date +%s.%N; }
# The value of a top-level number field of a record.json (written with one-space indent).
field() { sed -n "s/^ \"$2\": \([-0-9.eE+]*\),\{0,1\}\$/\1/p" "$1"; }
LOG="$WS/benchmark.log"
mkdir -p "$WS"
: >"$LOG"

echo "relume benchmark: $DATASET"
echo "workspace: $WS   host: $(nproc) cores, $(uname -m)"
printf '%-22s %10s %10s %14s\n' step "wall s" "record s" "peak MiB"
for stage in sfm mesh separate fit bake relight; do
  start=$(now)
  if ! "$RELUME" run "$DATASET/shoot" --workspace "$WS" --only "$stage" --force \
      --import-cameras "$DATASET/truth/cameras.json" --import-mesh "$DATASET/truth/mesh.obj" \
      --lights "$LIGHTS" >>"$LOG" 2>&1; then
    echo "benchmark: stage $stage failed; see $LOG" >&2
    tail -n 20 "$LOG" >&2
    exit 1
  fi
  wall=$(awk -v a="$start" -v b="$(now)" 'BEGIN { printf "%.2f", b - a }')
  dir=$stage; [[ $stage == bake ]] && dir=bundle
  record="$WS/$dir/record.json"
  seconds=$(field "$record" seconds); memory=$(field "$record" peak_memory_mib)
  printf '%-22s %10s %10.2f %14.0f\n' "$stage" "$wall" "$seconds" "$memory"
done

TIME=()
[[ -x /usr/bin/time ]] && TIME=(/usr/bin/time -v -o "$WS/evaluate.time")
for method in ibr fitted; do
  start=$(now)
  if ! "${TIME[@]}" "$RELUME" evaluate --bundle "$WS/bundle" --truth "$DATASET/truth" \
      --out "$WS/evaluate-$method" --method "$method" >>"$LOG" 2>&1; then
    echo "benchmark: evaluate --method $method failed; see $LOG" >&2
    tail -n 20 "$LOG" >&2
    exit 1
  fi
  wall=$(awk -v a="$start" -v b="$(now)" 'BEGIN { printf "%.2f", b - a }')
  memory="-"
  if [[ ${#TIME[@]} -gt 0 ]]; then
    memory=$(awk -F': ' '/Maximum resident set size/ { printf "%.0f", $2 / 1024 }' "$WS/evaluate.time")
  fi
  printf '%-22s %10s %10s %14s\n' "evaluate ($method)" "$wall" "-" "$memory"
done
if [[ $# -ge 2 || "${KEEP:-0}" == 1 ]]; then
  echo "metrics: $WS/evaluate-ibr/metrics.json, $WS/evaluate-fitted/metrics.json; log: $LOG"
else
  echo "(temporary workspace removed; give WORKSPACE or KEEP=1 to keep it)"
fi
