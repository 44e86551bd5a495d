#!/usr/bin/env bash
# LIGGGHTS-PUBLIC 3.8 and pellet_bench on the same bed, interleaved, for fair ratios of
# particle-steps per second (bench/liggghts/README.md).
#   bench/liggghts/run_side_by_side.sh [options] CHECKPOINT
# CHECKPOINT: a `pelletizer run` output folder or its checkpoint.bin, made from SCENE (the same
# size classes and counts). Options:
#   -s SCENE    scene file (default cases/paper_dry.cfg); the bed is placed in it as
#               pellet_bench --bed places it, dry (--liquid.water_content=0: LIGGGHTS has no
#               bridge law)
#   -t DT       time step (s) of both codes (default: the scene's run.dt, auto = t_c/steps)
#   -n STEPS    timed steps per run (default 300)
#   -k SKINS    neighbour skins (m), comma separated (default 0.00025,0.0005,0.001)
#   -r ROUNDS   interleaved rounds (default 3); odd rounds run LIGGGHTS first, even ones ours
#   -p NP       LIGGGHTS MPI ranks (default 2)
#   -j THREADS  pellet_bench threads (default 2)
#   -g GRID     LIGGGHTS processor grid, e.g. "2 1 1" (default "* * *": LIGGGHTS chooses)
#   -x ARGS     extra scene overrides for both codes, e.g. "--pan.rpm=30"
#   -f FRAME    bench (default): both start from the bed as pellet_bench --bed places it (its
#               place and motion relative to the pan, put into the scene's pan pose at t = 0,
#               no contact history); checkpoint: both start from the checkpoint's own state at
#               its time (pellet_bench --state CHECKPOINT, which keeps its contact history;
#               LIGGGHTS has none). -x must then rebuild the checkpoint's scene (the same
#               particles.settle_time, as the pan's phase depends on it), or pellet_bench
#               refuses the file
#   -o DIR      output folder (default bench-out/liggghts)
#   -E          export and check only (one short LIGGGHTS run and one pellet_bench run, 20
#               steps each), no timing
# Environment: LIGGGHTS (default liggghts), MPIRUN (mpirun), PELLET_BENCH
# (build/bench/pellet_bench), LIGGGHTS_EXPORT (build/bench/liggghts_export), NICE (empty; e.g.
# "nice -n 10").
# Writes DIR/export/ (the LIGGGHTS case), DIR/roundR/ (each run's output and /usr/bin/time -v),
# DIR/results.csv (one row per run) and DIR/summary.txt (also printed): per code and skin the
# particle-steps per second (median, min-max over the rounds), peak memory, particles lost, and
# the ratio pelletizer / LIGGGHTS per round at the same skin and best skin against best skin.
set -euo pipefail

scene=cases/paper_dry.cfg dt="" steps=300 skins=0.00025,0.0005,0.001 rounds=3 np=2 threads=2
grid="* * *" extra="" out=bench-out/liggghts export_only=0 frame=bench
usage() { awk 'NR > 1 && !/^#/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "$0"; exit 2; }
while getopts "s:t:n:k:r:p:j:g:x:o:f:Eh" opt; do
  case $opt in
    s) scene=$OPTARG ;; t) dt=$OPTARG ;; n) steps=$OPTARG ;; k) skins=$OPTARG ;;
    r) rounds=$OPTARG ;; p) np=$OPTARG ;; j) threads=$OPTARG ;; g) grid=$OPTARG ;;
    x) extra=$OPTARG ;; o) out=$OPTARG ;; f) frame=$OPTARG ;; E) export_only=1 ;; *) usage ;;
  esac
done
shift $((OPTIND - 1))
[[ $# -eq 1 ]] || usage
bed=$1
[[ $frame == bench || $frame == checkpoint ]] || { echo "error: -f $frame is not bench or checkpoint" >&2; exit 2; }
ckpt=$bed
[[ -d $bed ]] && ckpt=$bed/checkpoint.bin
[[ -f $ckpt ]] || { echo "error: no checkpoint at $ckpt" >&2; exit 2; }
LIGGGHTS=${LIGGGHTS:-liggghts}
MPIRUN=${MPIRUN:-mpirun}
PELLET_BENCH=${PELLET_BENCH:-build/bench/pellet_bench}
LIGGGHTS_EXPORT=${LIGGGHTS_EXPORT:-build/bench/liggghts_export}
NICE=${NICE:-}
for tool in "$PELLET_BENCH" "$LIGGGHTS_EXPORT"; do
  [[ -x $tool ]] || { echo "error: $tool not built (cmake --build build --target $(basename "$tool"))" >&2; exit 2; }
done
command -v "$LIGGGHTS" > /dev/null || { echo "error: $LIGGGHTS not found (apt-get install -y liggghts)" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "error: /usr/bin/time not found (apt-get install -y time)" >&2; exit 2; }
mpi_flags=()
[[ $(id -u) -eq 0 ]] && mpi_flags+=(--allow-run-as-root)  # OpenMPI refuses root otherwise

# The same scene for both: the bed placed dry, at DT when given.
# shellcheck disable=SC2206  # extra holds several options
scene_args=(--liquid.water_content=0 $extra)
[[ -n $dt ]] && scene_args+=("--run.dt=$dt")
mkdir -p "$out"
out=$(cd "$out" && pwd)
exp=$out/export
[[ $export_only -eq 1 ]] && steps=20
IFS=, read -r -a skin_list <<< "$skins"
$NICE "$LIGGGHTS_EXPORT" "$scene" --bed "$ckpt" --frame "$frame" --out "$exp" --steps "$steps" \
  "${scene_args[@]}" |
  tee "$out/export.log"
atoms0=$(awk '$1 == "atoms" { print $2 }' "$exp/export.txt")
dt_used=$(awk '$1 == "dt" { print $2 }' "$exp/export.txt")
# --measure-dt always: with --state pellet_bench would otherwise keep the checkpoint's dt.
bench_args=("${scene_args[@]}" --steps "$steps" --threads "$threads" --repeat 1 --measure-dt "$dt_used")
if [[ $frame == bench ]]; then bench_args+=(--bed "$ckpt"); else bench_args+=(--state "$ckpt"); fi

# One LIGGGHTS run: each rank under /usr/bin/time -v (peak memory is their sum).
run_liggghts() {  # dir skin round
  local tag=$1/lg_skin$2 load
  load=$(cut -d' ' -f1 /proc/loadavg)
  # shellcheck disable=SC2016  # expanded by the sh of each rank
  (cd "$exp" && OMP_NUM_THREADS=1 $NICE "$MPIRUN" "${mpi_flags[@]}" -np "$np" sh -c \
    'exec /usr/bin/time -v -o "$0.rss.$OMPI_COMM_WORLD_RANK" "$1" -in in.bench -log "$0.log" \
       -echo none -var skin "$2" -var steps "$3" -var procs "$4"' \
    "$tag" "$LIGGGHTS" "$2" "$steps" "$grid" > "$tag.screen" 2>&1) ||
    { echo "error: LIGGGHTS failed, see $tag.screen" >&2; tail -5 "$tag.screen" >&2; exit 1; }
  awk -v skin="$2" -v atoms0="$atoms0" -v round="$3" -v load="$load" '
    FILENAME ~ /\.log$/ && /^Loop time of/ { t = $4; p = $6; m = $9; k = $12 }
    FILENAME ~ /\.log$/ && /^(Pair|Neigh|Comm|Other) +time/ { pct[$1] = $NF; gsub(/[()]/, "", pct[$1]) }
    FILENAME ~ /\.log$/ && /^Neighbor list builds/ { builds = $NF }
    FILENAME ~ /\.log$/ && /^Nlocal:/ { balance = $4 "/" $6 }
    FILENAME ~ /\.log$/ && $1 == "Step" { for (i = 1; i <= NF; ++i) col[$i] = i; inrun = 1; next }
    FILENAME ~ /\.log$/ && inrun && $1 ~ /^[0-9]+$/ { through = $(col["n_throug"]); rim = $(col["n_over_r"]) }
    FILENAME ~ /\.log$/ && /^Loop time of/ { inrun = 0 }
    /Maximum resident set size/ { rss += $NF; if ($NF > rmax) rmax = $NF }
    END {
      if (t == "") { print "error: no Loop time line" > "/dev/stderr"; exit 1 }
      # builds: of both runs (warm-up and timed) in the last summary
      # lost: atoms gone from the box, plus those through the pan wall or over its rim at the end
      printf "%s,liggghts,%s,%.6g,%.6g,%d,%.1f,%.1f,%d,Pair %s%% Neigh %s%% Comm %s%% Other(walls+integration) %s%%; %s list builds; atoms per rank max/min %s; lost: %d left the box + %d through the wall + %d over the rim; load before %s\n",
             round, skin, k * m / t, 1e3 * t / m, k, rss / 1024, rmax / 1024, atoms0 - k + through + rim,
             pct["Pair"], pct["Neigh"], pct["Comm"], pct["Other"], builds, balance, atoms0 - k, through, rim, load }' \
    "$tag.log" "$tag".rss.* >> "$out/results.csv"
}

# One pellet_bench run under /usr/bin/time -v. Its particle-steps/s counts parked particles too;
# here it is scaled to the particles in the pan, as LIGGGHTS counts its atoms.
run_ours() {  # dir skin round
  local tag=$1/ours_skin$2 load
  load=$(cut -d' ' -f1 /proc/loadavg)
  OMP_NUM_THREADS=$threads $NICE /usr/bin/time -v -o "$tag.rss" "$PELLET_BENCH" "$scene" \
    "${bench_args[@]}" --measure-skin "$2" > "$tag.txt" 2>&1 ||
    { echo "error: pellet_bench failed, see $tag.txt" >&2; tail -5 "$tag.txt" >&2; exit 1; }
  awk -v skin="$2" -v round="$3" -v load="$load" '
    /^bed: / { inpan = $2; parked = $7 }
    /particle-steps\/s, .* ms\/step/ {
      for (i = 1; i <= NF; ++i) { if ($i == "particle-steps/s,") pss = $(i - 1); if ($i ~ /^ms\/step/) ms = $(i - 1) }
      match($0, /rebuilt every [0-9]+ steps/); lists = substr($0, RSTART + 14, RLENGTH - 20) }
    /after the .* timed runs:/ { for (i = 1; i <= NF; ++i) if ($i == "particles" && $(i + 1) == "spilled") lost = $(i - 1)
                                  guards = $0; sub(/.*guards: /, "", guards); gsub(/,/, ";", guards) }
    /stages:/ { stages = $0; sub(/^ *stages: */, "", stages); sub(/ \(one pass\)/, "", stages) }
    /heap peaked at/ { match($0, /peaked at [0-9]+/); heap = substr($0, RSTART + 10, RLENGTH - 10) }
    /Maximum resident set size/ { rss = $NF }
    END {
      if (pss == "") { print "error: no particle-steps/s line" > "/dev/stderr"; exit 1 }
      pss_inpan = pss * inpan / (inpan + parked)
      printf "%s,pelletizer,%s,%.6g,%.6g,%d,%.1f,%.1f,%d,%s; list every %s steps; one System heap peak %s B/particle; guards %s; load before %s\n",
             round, skin, pss_inpan, ms, inpan, rss / 1024, rss / 1024, lost, stages, lists, heap, guards, load }' \
    "$tag.txt" "$tag.rss" >> "$out/results.csv"
}

load=$(cut -d' ' -f1 /proc/loadavg)
awk -v l="$load" 'BEGIN { exit !(l > 0.5) }' &&
  echo "warning: load average $load before the runs: the machine is not idle, the figures will say so" >&2
echo "round,code,skin_m,particle_steps_per_s,ms_per_step,particles,peak_rss_MiB,largest_process_MiB,lost,notes" > "$out/results.csv"
if [[ $export_only -eq 1 ]]; then
  mkdir -p "$out/check"
  run_liggghts "$out/check" "${skin_list[0]}" check
  run_ours "$out/check" "${skin_list[0]}" check
  cat "$out/results.csv"
  # The data file as LIGGGHTS read it: its step-0 kinetic energies against the exported ones.
  awk '$1 == "ke_translational" { et = $2 } $1 == "ke_rotational" { er = $2 }
       $1 == "Step" && !done { for (i = 1; i <= NF; ++i) col[$i] = i; getline; lt = $(col["KinEng"]); lr = $(col["erot"]); done = 1 }
       END { printf "kinetic energy at step 0: exported %.8g + %.8g J, LIGGGHTS read %.8g + %.8g J\n", et, er, lt, lr }' \
    "$exp/export.txt" "$out/check/lg_skin${skin_list[0]}.log"
  echo "export and check done ($steps steps each; nothing timed): $out"
  exit 0
fi

for r in $(seq 1 "$rounds"); do
  mkdir -p "$out/round$r"
  for skin in "${skin_list[@]}"; do
    if (( r % 2 == 1 )); then
      run_liggghts "$out/round$r" "$skin" "$r"; run_ours "$out/round$r" "$skin" "$r"
    else
      run_ours "$out/round$r" "$skin" "$r"; run_liggghts "$out/round$r" "$skin" "$r"
    fi
    echo "round $r skin $skin: $(tail -2 "$out/results.csv" | cut -d, -f2,4 | tr '\n' ' ')"
  done
done

# Summary: medians and ranges over the rounds.
awk -F, -v np="$np" -v threads="$threads" -v dt="$dt_used" -v steps="$steps" -v rounds="$rounds" \
    -v scene="$scene" -v bed="$ckpt" -v atoms0="$atoms0" -v frame="$frame" '
  function median(s,   a, n, i, j, t) {  # s: space-separated numbers
    n = split(s, a, " ")
    for (i = 2; i <= n; ++i) { t = a[i]; for (j = i - 1; j >= 1 && a[j] + 0 > t + 0; --j) a[j + 1] = a[j]; a[j + 1] = t }
    lo = a[1]; hi = a[n]
    return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
  }
  NR == 1 { next }
  { key = $2 SUBSEP $3; v[key] = v[key] " " $4
    if (!($3 in seen)) { seen[$3] = 1; skins[++nskins] = $3 }
    if (!($1 in seenr)) { seenr[$1] = 1; rounds_seen[++nrounds] = $1 }
    if ($7 + 0 > mem[$2]) mem[$2] = $7 + 0
    if ($9 + 0 > lost[$2]) lost[$2] = $9 + 0
    pss[$1, $2, $3] = $4
    if ($4 + 0 > best[$1, $2]) best[$1, $2] = $4 + 0 }
  END {
    printf "scene %s, bed %s (%s frame): %d particles, dt = %s s, %d timed steps, %d rounds\n", scene, bed, frame, atoms0, dt, steps, rounds
    printf "LIGGGHTS: %d MPI ranks; pelletizer: %d threads\n\n", np, threads
    printf "%-10s %-9s %-34s %s\n", "code", "skin (m)", "particle-steps/s median (range)", "ratio pelletizer/LIGGGHTS median (range)"
    split("liggghts pelletizer", codes, " ")
    for (i = 1; i <= nskins; ++i) {
      s = skins[i]
      for (ci = 1; ci <= 2; ++ci) {
        c = codes[ci]
        m = median(v[c, s]); printf "%-10s %-9s %-34s", c, s, sprintf("%.3g (%.3g-%.3g)", m, lo, hi)
        if (c == "pelletizer") {
          r = ""
          for (k = 1; k <= nrounds; ++k) if (pss[rounds_seen[k], "liggghts", s] > 0)
            r = r " " pss[rounds_seen[k], "pelletizer", s] / pss[rounds_seen[k], "liggghts", s]
          m = median(r); printf "%.3g (%.3g-%.3g)", m, lo, hi
        }
        printf "\n"
      }
    }
    r = ""
    for (k = 1; k <= nrounds; ++k) if (best[rounds_seen[k], "liggghts"] > 0)
      r = r " " best[rounds_seen[k], "pelletizer"] / best[rounds_seen[k], "liggghts"]
    m = median(r)
    printf "\nbest skin against best skin, per round: ratio %.3g (%.3g-%.3g)\n", m, lo, hi
    printf "peak memory (max over runs; LIGGGHTS: sum of its ranks): LIGGGHTS %.1f MiB, pelletizer %.1f MiB\n", mem["liggghts"], mem["pelletizer"]
    printf "particles lost (max over runs): LIGGGHTS %d (left the box, through the pan wall or over the rim), pelletizer %d (spilled over the rim; through the mesh would trip its guard, see notes)\n", lost["liggghts"], lost["pelletizer"]
  }' "$out/results.csv" | tee "$out/summary.txt"
echo "details: $out/results.csv"
