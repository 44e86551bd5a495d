#!/bin/bash
# Rolling resistance against water on the quick charge: pelletizer sweep over
# contact.rolling_friction = 0, 0.05, 0.1 and liquid.water_content = 0, 0.08 from one settled dry
# bed, three revolutions each, compared over the last two; then the same sweep once more with
# every particle moved by up to 1e-9 m (particles.perturbation), whose difference from the first
# is the chaos floor of each measure. About 10 minutes on 2 cores.
#   cases/rolling/reproduce.sh          (run from anywhere)
# Raw output: out/rolling/{sweep,twin} under the repository (not in git); the comparisons go to
# cases/rolling/results/. Binary: $PELLETIZER, default build/src/pelletizer.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cd "$root"
sim="${PELLETIZER:-$root/build/src/pelletizer}"
sweep() {  # sweep NAME [--key=value ...]
  local name="$1" dir="out/rolling/$1"
  shift
  local resume=()
  [ -d "$dir" ] && resume=(--resume)
  "$sim" sweep cases/quick.cfg --vary contact.rolling_friction=0,0.05,0.1 \
    --vary liquid.water_content=0,0.08 --run.duration=4.62 --t-min 1.54 --no-snapshots \
    --out "$dir" --quiet "${resume[@]}" "$@"
}
sweep sweep
sweep twin --particles.perturbation=1e-9
for name in sweep twin; do
  mkdir -p "$here/results/$name"
  cp "out/rolling/$name/compare/compare.csv" "out/rolling/$name/compare/compare.md" \
    "out/rolling/$name/sweep.csv" "$here/results/$name/"
done
cp out/rolling/sweep/compare/compare_height.png "$here/results/"
echo "results: $here/results"
