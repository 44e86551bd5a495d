#!/usr/bin/env bash
# Two pellet_bench settings timed at the same time, one thread each, each pinned to one of the
# two vCPUs, then swapped: a comparison that the VM's drift (up to 2x within an hour, see
# README.md) does not decide, since both sides run through the same phase. Average the two
# halves of a round: the vCPUs themselves may run at different speeds.
#   bench/paired.sh ROUNDS "label|binary|scene.cfg|state file|extra args" "label|...|..."
# e.g. the build in build/ against an older one, on the dry bed at dt = 1e-6:
#   bench/paired.sh 2 "old|old/bench/pellet_bench|cases/paper_dry.cfg|bench-state/paper_mix.bin|--run.dt=1e-5 --measure-dt 1e-6" \
#                     "new|build/bench/pellet_bench|cases/paper_dry.cfg|bench-state/paper_mix.bin|--run.dt=1e-5 --measure-dt 1e-6"
# env STEPS (default 200), REPEAT (2). Each side needs a settled --state bed (made by an earlier
# pellet_bench run); prints ms/step, the stages (ms) and the touching pairs of each run.
set -euo pipefail
[[ $# -eq 3 ]] || { echo "usage: $0 ROUNDS SPEC_A SPEC_B (see the header)" >&2; exit 2; }
rounds=$1
spec_a=$2
spec_b=$3
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
one() {  # cpu spec
  local label bin cfg state extra
  IFS='|' read -r label bin cfg state extra <<< "$2"
  # shellcheck disable=SC2086  # extra holds several options
  OMP_NUM_THREADS=1 taskset -c "$1" "$bin" "$cfg" --particles.settle_time=0.3 --run.duration=0.01 \
    --steps "${STEPS:-200}" --repeat "${REPEAT:-2}" --threads 1 --state "$state" $extra 2>&1 |
    awk -v l="$label" -v c="$1" '
      /threads 1:/ && !d1 { match($0, /[0-9.]+ ms\/step/); ms = substr($0, RSTART, RLENGTH - 8) + 0; d1 = 1 }
      /stages:/ && !d2 { split($0, a, /[ %]+/)
        for (k in a) { if (a[k] == "neighbours") nb = a[k + 1]; if (a[k] == "pair") pf = a[k + 2]
                       if (a[k] == "wall") wf = a[k + 2]; if (a[k] == "predict+correct") pc = a[k + 1] }
        d2 = 1 }
      /pairs touching:/ && !d3 { tp = $3; d3 = 1 }
      END { if (!d1) { printf "%s cpu%s: no timing in the output (bad spec?)\n", l, c; exit 1 }
            printf "%-10s cpu%s %.3f ms/step | nb %.3f pair %.3f wall %.3f pc %.3f | touching %s\n",
                   l, c, ms, ms * nb / 100, ms * pf / 100, ms * wf / 100, ms * pc / 100, tp }'
}
for r in $(seq 1 "$rounds"); do
  one 0 "$spec_a" > "$out/a0" & one 1 "$spec_b" > "$out/b1" & wait
  one 1 "$spec_a" > "$out/a1" & one 0 "$spec_b" > "$out/b0" & wait
  echo "round $r"
  cat "$out/a0" "$out/b1" "$out/a1" "$out/b0"
done
