#!/bin/bash
# Builds the libFuzzer targets (clang, ASan + UBSan) and runs each for SECONDS on its corpus,
# seeded from the repository's own inputs:
#   tests/fuzz/run.sh [SECONDS (60) | runs=N] [BUILD_DIR (build-fuzz)]
# runs=N: N inputs each from random seed 1 instead of a time: about the same work on any machine,
# mostly the same inputs (the corpus still grows a little differently from run to run; CI uses it
# on a fresh corpus).
# Prints, per target, the executions, the corpus size and the findings; exits 1 if any target
# found a crash, a leak, a timeout or an unexpected exception (the inputs are then in
# BUILD_DIR/findings/TARGET/). The corpora grow in BUILD_DIR/corpus (or $FUZZ_CORPUS). Needs
# clang and libclang-rt-14-dev.
set -euo pipefail
limit="${1:-60}"
if [[ "$limit" == runs=* ]]; then
  budget=(-runs="${limit#runs=}" -seed=1)
else
  budget=(-max_total_time="$limit")
fi
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${2:-$root/build-fuzz}"
cmake -S "$root" -B "$build" -DPELLET_FUZZ=ON -DCMAKE_BUILD_TYPE=Fuzz \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ >/dev/null
cmake --build "$build" -j"$(nproc)" --target fuzz_stl fuzz_scene fuzz_checkpoint >/dev/null

corpus="${FUZZ_CORPUS:-$build/corpus}"
seed() {  # seed TARGET FILES...: copies the files under 64 KiB into the target's corpus
  local dir="$corpus/$1"
  shift
  mkdir -p "$dir"
  for f in "$@"; do
    [ -f "$f" ] && [ "$(stat -c %s "$f")" -lt 65536 ] && cp -n "$f" "$dir/" || true
  done
}
seed stl "$root"/tests/data/geometry/* "$root"/geometry/meshes/*.stl
seed scene "$root"/cases/*.cfg "$root"/cases/paper/*.cfg "$root"/tests/data/fuzz/*.cfg
seed checkpoint "$root"/tests/data/fuzz/*.bin

status=0
printf "%-11s %12s %8s %s\n" target executions corpus findings
for t in stl scene checkpoint; do
  findings="$build/findings/$t"
  mkdir -p "$findings"
  log="$build/fuzz_$t.log"
  rc=0
  (cd "$findings" && "$build/tests/fuzz/fuzz_$t" "${budget[@]}" -max_len=65536 \
    -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 "$corpus/$t") >"$log" 2>&1 || rc=$?
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  found=$(find "$findings" -type f | wc -l)
  printf "%-11s %12s %8s %s\n" "$t" "$runs" "$(ls "$corpus/$t" | wc -l)" \
    "$([ "$rc" -eq 0 ] && [ "$found" -eq 0 ] && echo none || echo "$found (exit $rc, $log)")"
  [ "$rc" -eq 0 ] && [ "$found" -eq 0 ] || status=1
done
exit $status
