# Plot of bench/cost_vs_n.csv and bench/contacts_vs_n.csv (written by bench/cost_vs_n.sh); run from the repository root.
set terminal pngcairo size 800,500 noenhanced
set output "bench/cost_vs_n.png"
set datafile separator ","
set logscale x
set xrange [3500:700000]
set xlabel "particles N"
set ylabel "wall-clock ns per particle-step"
set y2label "touching pairs per particle"
set y2range [0:1.5]
set y2tics
set ytics nomirror
set title "paper mix, dry, dt = 1e-6 s: median of interleaved rounds, bars min-max"
set key bottom center
set yrange [0:180]
plot "< awk -F, 'NR > 1 && $3 == 1' bench/cost_vs_n.csv" using 1:5:6:7 with yerrorlines title "1 thread", \
     "< awk -F, 'NR > 1 && $3 == 2' bench/cost_vs_n.csv" using 1:5:6:7 with yerrorlines title "2 threads", \
     "bench/contacts_vs_n.csv" using 1:2 axes x1y2 with linespoints dashtype 2 title "touching pairs per particle (right)"
