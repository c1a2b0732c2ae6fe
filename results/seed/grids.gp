# The seed's U = 0.030 m/s bed on two fluid grids (issue 16; results/seed/ensemble.sh):
# left, the 2 Hz harmonic of the solid fraction versus height, ensemble complex mean with
# the members' scatter (voidwave analyze RUN... --ensemble-out), vibrated (A = 1.5 mm) and
# still (the same harmonic of the bed's own noise); right, the mean solid fraction (W-slab
# definition, PHYSICS.md §4) with Di Felice's phi0 = 0.428.
# usage: gnuplot -e "dir='results/seed'" results/seed/grids.gp   (writes dir/grids.png)
if (!exists("dir")) dir = "."
set terminal pngcairo size 1200,520 font ",11"
set output dir."/grids.png"
set datafile separator ","
set key top right font ",10"
set multiplot layout 1,2
set xlabel "height above the mean piston [m]"
set ylabel "|X| of the 2 Hz harmonic of phi"
set logscale y
set yrange [1e-4:0.5]
set xrange [0:0.14]
set title "2 Hz harmonic, 4 members each (error bars: member scatter)" noenhanced
plot dir."/grid-seed-u030-vibrated.csv" skip 2 using 1:3:5 with yerrorlines lc rgb "#c03020" pt 7 ps 0.5 title "seed grid 10 mm, vibrated", \
     dir."/grid-fine-u030-vibrated.csv" skip 2 using 1:3:5 with yerrorlines lc rgb "#2050c0" pt 5 ps 0.5 title "fine grid 2.5 mm, vibrated", \
     dir."/grid-seed-u030-still.csv" skip 2 using 1:3 with lines dt 2 lc rgb "#c03020" title "seed grid, still (noise)", \
     dir."/grid-fine-u030-still.csv" skip 2 using 1:3 with lines dt 2 lc rgb "#2050c0" title "fine grid, still (noise)"
unset logscale y
set ylabel "mean solid fraction (W-slab)"
set yrange [0.38:0.50]
set title "mean solid fraction" noenhanced
plot dir."/grid-seed-u030-vibrated.csv" skip 2 using 1:2 with lines lc rgb "#c03020" lw 2 title "seed grid, vibrated", \
     dir."/grid-fine-u030-vibrated.csv" skip 2 using 1:2 with lines lc rgb "#2050c0" lw 2 title "fine grid, vibrated", \
     dir."/grid-seed-u030-still.csv" skip 2 using 1:2 with lines dt 2 lc rgb "#c03020" title "seed grid, still", \
     dir."/grid-fine-u030-still.csv" skip 2 using 1:2 with lines dt 2 lc rgb "#2050c0" title "fine grid, still", \
     0.428 with lines lc rgb "#303030" dt 3 title "Di Felice phi0"
unset multiplot
