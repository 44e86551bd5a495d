#!/bin/bash
# Redoes cases/paper from nothing: the settled bed, the wet and dry runs (3 revolutions each), their
# twins perturbed by 1e-12 m (1 revolution each: the chaos floor), then the analysis and figures.
#   cases/paper/reproduce.sh [runs|analysis|all]     (default all; run from anywhere)
# Raw output goes to out/paper/ under the repository (not in git); the derived data and figures
# to cases/paper/results/. A run that was interrupted is continued with --resume; a finished one
# is left as it is. The wall time of each part is appended to out/paper/wall_times.csv.
# Binaries: $PELLETIZER and $PELLETIZER_VIZ, default build/src/pelletizer, build/viz/pelletizer-viz.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cd "$root"
sim="${PELLETIZER:-$root/build/src/pelletizer}"
viz="${PELLETIZER_VIZ:-$root/build/viz/pelletizer-viz}"
stage="${1:-all}"
mkdir -p out/paper
times=out/paper/wall_times.csv
[ -f "$times" ] || echo "part,wall_s" >"$times"

timed() {  # timed NAME CMD...: runs CMD, appends its wall time
  local name="$1" t0
  shift
  t0=$(date +%s)
  echo "== $name: $*"
  "$@"
  echo "$name,$(($(date +%s) - t0))" >>"$times"
}

run() {  # run NAME SCENE [--key=value ...]: a fresh run, or the interrupted one continued
  local name="$1" scene="$2" dir="out/paper/$1"
  shift 2
  local resume=()
  [ -f "$dir/checkpoint.bin" ] && resume=(--resume)
  timed "run $name" "$sim" run "$here/$scene" --output.dir="$dir" "$@" "${resume[@]}"
}

if [ "$stage" = runs ] || [ "$stage" = all ]; then
  run settle settle.cfg
  run dry dry.cfg
  run wet wet.cfg
  # The twins: the same start moved by up to 1e-12 m, one revolution.
  run wet_twin wet.cfg --particles.perturbation=1e-12 --run.duration=1.54
  run dry_twin dry.cfg --particles.perturbation=1e-12 --run.duration=1.54
fi

if [ "$stage" = analysis ] || [ "$stage" = all ]; then
  timed "analysis" "$viz" paper out/paper/dry out/paper/wet \
    --twins out/paper/dry_twin,out/paper/wet_twin --out "$here/results"
fi
