# Plots bench/side_by_side_vs_n.csv (from bench/liggghts/run_side_by_side.sh at each N): gnuplot bench/side_by_side_vs_n.gp
set terminal pngcairo size 800,500
set output 'bench/side_by_side_vs_n.png'
set datafile separator ','
set logscale xy
set xlabel 'particles in the pan'
set ylabel 'ns per particle-step (2 cores)'
set title 'Cost per particle-step against N: paper mix scaled, dt = 1e-6 s, each code at its best skin'
set key top right
set grid
plot '< grep liggghts bench/side_by_side_vs_n.csv' using 1:5 with linespoints lw 2 title 'LIGGGHTS-PUBLIC 3.8 (mpirun -np 2)', \
     '< grep pelletizer bench/side_by_side_vs_n.csv' using 1:5 with linespoints lw 2 title 'pelletizer (2 threads)'
