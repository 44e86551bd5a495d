#!/usr/bin/env bash
# Runs the benchmark cases of issue 8's LIGGGHTS table (dry, paper pan, 50 deg, 39 rpm):
#   paper mix (55,202 spheres) at dt = 1e-6 and 1e-5, and 55,000 spheres of 2 mm at dt = 1e-6,
# on 1 and 2 threads; the wet paper scene and the wet law on the dry bed at both dt; plus the
# paper mix at N = 5,000 .. 55,202 for the cost-per-particle-step plot. Settled beds are
# prepared once and kept in $STATE (default bench-state/): the first run takes long (it settles
# each bed 0.3 s and spins it 0.1 s at dt = auto), later runs only time.
# With LARGE=1 the plot also gets 500,000 spheres of the mix in the paper pan scaled 2.09x (its
# volume 9.1x); settling that bed (0.25 s + 0.05 s) takes about 35 minutes on 2 cores.
#   bench/run_table.sh [BUILD_DIR]       (default build) -> $OUT/table.txt, $OUT/cost_vs_n.{csv,png}
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
bench="$build/bench/pellet_bench"
state=${STATE:-bench-state}
out=${OUT:-bench-out}
steps=${STEPS:-200}
repeat=${REPEAT:-3}
mkdir -p "$state" "$out"
[[ -x "$bench" ]] || { echo "error: $bench not built (cmake --build $build --target pellet_bench)" >&2; exit 2; }
common=(--run.dt=auto --particles.settle_time=0.3 --run.duration=0.1 --repeat "$repeat")

run() {  # name, extra args... (scene: $CFG, default the dry paper scene)
  local name=$1
  shift
  echo "== $name" | tee -a "$out/table.txt"
  OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-ACTIVE} "$bench" "${CFG:-cases/paper_dry.cfg}" "${common[@]}" \
    --state "$state/$name.bin" "$@" | tee -a "$out/table.txt"
}

: > "$out/table.txt"
run paper_mix --steps "$steps" --threads 1,2 --measure-dt 1e-6,1e-5
run mono_2mm --particles.diameters=0.002 --particles.counts=55000 --steps "$steps" \
  --threads 1,2 --measure-dt 1e-6
# Wet (w = 0.08) with its own bed, and the wet law on the dry paper bed (--bed: the same
# contacts, no history), which tells the bridge law's cost from the wet bed's extra contacts.
# The wet bed settles at dt = auto (t_c/10 with the dashpot cap). Uncapped, at 1e-5 (t_c/10) a
# fine particle went through the mesh during the preparation and the guard stopped it.
# (A later --run.dt overrides the common one.)
CFG=cases/paper_wet.cfg run paper_wet --run.dt=auto --steps "$steps" --threads 1,2 \
  --measure-dt 1e-6,1e-5
echo "== wet_on_dry_bed" | tee -a "$out/table.txt"
OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-ACTIVE} "$bench" cases/paper_wet.cfg "${common[@]}" \
  --bed "$state/paper_mix.bin" --steps "$steps" --threads 1,2 --measure-dt 1e-6,1e-5 |
  tee -a "$out/table.txt"

# Cost per particle-step against N: the paper mix scaled down (same fractions).
echo "n,dt,threads,particle_steps_per_s,ns_per_particle_step" > "$out/cost_vs_n.csv"
for n in 5000 10000 20000 55202 ${LARGE:+500000}; do
  counts=$(awk -v n="$n" 'BEGIN { split("2,43,1466,11868,41823", c, ","); t = 55202;
    s = 0; for (k = 1; k <= 4; ++k) { m[k] = int(c[k] * n / t + 0.5); if (m[k] < 1) m[k] = 1; s += m[k] }
    printf "%d,%d,%d,%d,%d", m[1], m[2], m[3], m[4], n - s }')
  name="mix_$n"
  [[ $n == 55202 ]] && name=paper_mix
  large=()
  [[ $n == 500000 ]] && large=(--pan.mesh_scale=2.09 --particles.settle_time=0.25 --run.duration=0.05)
  run "$name" --particles.counts="$counts" "${large[@]}" --steps "$steps" --threads 1,2 --measure-dt 1e-6 |
    sed -nE 's/^dt = ([^ ]+) s, skin [^ ]+ m, threads ([0-9]+): ([^ ]+) particle-steps.*/\1 \2 \3/p' |
    awk -v n="$n" '{ printf "%d,%s,%s,%s,%.1f\n", n, $1, $2, $3, 1e9 / $3 }' >> "$out/cost_vs_n.csv"
done
if command -v gnuplot > /dev/null; then
  gnuplot <<EOF
set terminal pngcairo size 800,500 noenhanced
set output "$out/cost_vs_n.png"
set datafile separator ","
set logscale x
set xlabel "particles N"
set ylabel "wall-clock ns per particle-step"
set title "pellet_bench, paper mix, dry, dt = 1e-6 s"
set key top left
set yrange [0:*]
plot "< awk -F, 'NR > 1 && \$3 == 1' $out/cost_vs_n.csv" using 1:5 with linespoints title "1 thread", \
     "< awk -F, 'NR > 1 && \$3 == 2' $out/cost_vs_n.csv" using 1:5 with linespoints title "2 threads"
EOF
  echo "plot: $out/cost_vs_n.png"
fi
