#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan; the "fuzz" preset, build-fuzz/) and runs
# each on its seeds in tests/fuzz/corpus/<target>/ (with tests/fuzz/<target>.dict) for SECONDS
# (default 600).
#   scripts/fuzz.sh [SECONDS] [TARGET...]      e.g. scripts/fuzz.sh 60 light_json_fuzz
# New inputs go to build-fuzz/corpus/<target>/, findings to build-fuzz/artifacts/<target>/,
# logs to build-fuzz/logs/<target>.log. Exits non-zero when any target found something.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SECONDS_EACH="${1:-600}"
shift || true
TARGETS=("$@")
if [[ ${#TARGETS[@]} -eq 0 ]]; then
  for f in "$ROOT"/tests/fuzz/*_fuzz.cc; do TARGETS+=("$(basename "$f" .cc)"); done
fi
JOBS="${JOBS:-2}"
# The targets write each input to a scratch file: in a private folder, in memory if possible.
shm=/tmp
[[ -d /dev/shm && -w /dev/shm ]] && shm=/dev/shm
TMPDIR="$(mktemp -d "$shm/relume-fuzz.XXXXXX")"
export TMPDIR
trap 'rm -rf "$TMPDIR"' EXIT

cd "$ROOT"
cmake --preset fuzz >/dev/null
nice cmake --build build-fuzz -j "$JOBS" --target "${TARGETS[@]}"

failed=0
for t in "${TARGETS[@]}"; do
  seeds="$ROOT/tests/fuzz/corpus/${t%_fuzz}"
  work="$ROOT/build-fuzz/corpus/$t" artifacts="$ROOT/build-fuzz/artifacts/$t"
  log="$ROOT/build-fuzz/logs/$t.log"
  mkdir -p "$work" "$artifacts" "$(dirname "$log")"
  echo "fuzz.sh: $t for ${SECONDS_EACH}s (log $log)"
  dict=()
  [[ -f "$ROOT/tests/fuzz/${t%_fuzz}.dict" ]] && dict=(-dict="$ROOT/tests/fuzz/${t%_fuzz}.dict")
  rc=0
  ASAN_OPTIONS="detect_leaks=1" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    nice -n 19 "build-fuzz/bin/$t" -max_total_time="$SECONDS_EACH" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$artifacts/" "${dict[@]}" "$work" "$seeds" >"$log" 2>&1 || rc=$?
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || true)
  if [[ $rc -ne 0 ]]; then
    failed=1
    echo "fuzz.sh: $t FOUND A PROBLEM (exit $rc) after ${execs:-?} executions; see $log and $artifacts/"
  else
    echo "fuzz.sh: $t ran ${execs:-?} executions in ${SECONDS_EACH}s without a finding"
  fi
done
exit $failed
