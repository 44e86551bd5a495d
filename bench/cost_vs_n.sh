#!/usr/bin/env bash
# Cost per particle-step against N, in interleaved rounds: each round times every bed once on
# 1 and on 2 threads (separate processes), so a drift of the VM's speed shows as spread within
# one N instead of as a slope over N. Uses the settled beds that bench/run_table.sh keeps in
# $STATE (mix_5000 .. mix_20000, paper_mix, and mix_500000 with LARGE=1 there).
#   bench/cost_vs_n.sh [ROUNDS] [BUILD_DIR]  -> bench/cost_vs_n.csv (median, min, max per N and
#                                              thread count), bench/contacts_vs_n.csv, and with
#                                              gnuplot bench/cost_vs_n.png
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-5}
bench="${2:-build}/bench/pellet_bench"
state=${STATE:-bench-state}
[[ -x "$bench" ]] || { echo "error: $bench not built" >&2; exit 2; }
raw=$(mktemp)
contacts=$(mktemp)
trap 'rm -f "$raw" "$contacts"' EXIT
for r in $(seq "$rounds"); do
  for n in 5000 10000 20000 55202 500000; do
    name="mix_$n"
    [[ $n == 55202 ]] && name=paper_mix
    [[ -f "$state/$name.bin" ]] || { echo "note: no $state/$name.bin, N = $n left out" >&2; continue; }
    counts=$(awk -v n="$n" 'BEGIN { split("2,43,1466,11868,41823", c, ","); t = 55202;
      s = 0; for (k = 1; k <= 4; ++k) { m[k] = int(c[k] * n / t + 0.5); if (m[k] < 1) m[k] = 1; s += m[k] }
      printf "%d,%d,%d,%d,%d", m[1], m[2], m[3], m[4], n - s }')
    scene=(--particles.settle_time=0.3 --run.duration=0.1)
    [[ $n == 500000 ]] && scene=(--pan.mesh_scale=2.09 --particles.settle_time=0.25 --run.duration=0.05)
    for th in 1 2; do
      out=$(OMP_NUM_THREADS=$th "$bench" cases/paper_dry.cfg --run.dt=1e-5 "${scene[@]}" \
        --particles.counts="$counts" --steps 200 --repeat 2 --threads "$th" --measure-dt 1e-6 \
        --state "$state/$name.bin" 2>&1)
      ps=$(sed -nE 's/^dt = [^ ]+ s, skin [^ ]+ m, threads [0-9]+: ([^ ]+) particle-steps.*/\1/p' <<< "$out")
      echo "$n $th $ps" >> "$raw"
      [[ $r == 1 && $th == 2 ]] &&
        sed -nE "s/^  pairs touching: ([0-9]+).*/$n \1/p" <<< "$out" >> "$contacts"
      echo "round $r, N = $n, $th thread(s): $ps particle-steps/s" >&2
    done
  done
done
{
  echo "n,dt,threads,particle_steps_per_s,ns_per_particle_step,ns_min,ns_max,rounds"
  for n in 5000 10000 20000 55202 500000; do
    for th in 2 1; do
      awk -v n="$n" -v th="$th" '$1 == n && $2 == th { printf "%.6f\n", 1e9 / $3 }' "$raw" |
        sort -g | awk -v n="$n" -v th="$th" '{ v[++k] = $1 }
          END { if (!k) exit; m = k % 2 ? v[(k + 1) / 2] : (v[k / 2] + v[k / 2 + 1]) / 2;
                printf "%d,1e-06,%d,%.3g,%.1f,%.1f,%.1f,%d\n", n, th, 1e9 / m, m, v[1], v[k], k }'
    done
  done
} > bench/cost_vs_n.csv
{
  echo "# n, touching pairs per particle (pellet_bench \"pairs touching\" / N, first round)"
  awk '{ printf "%d,%.3f\n", $1, $2 / $1 }' "$contacts"
} > bench/contacts_vs_n.csv
cat bench/cost_vs_n.csv
if command -v gnuplot > /dev/null; then
  gnuplot bench/cost_vs_n.gp
  echo "plot: bench/cost_vs_n.png"
fi
