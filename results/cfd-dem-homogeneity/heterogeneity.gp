# heterogeneity.png from heterogeneity.csv (profiles.py); run: gnuplot -e "dir='.'" heterogeneity.gp
# Left: the cells' voidage spread per row. Right: the measured excess solid fraction per row
# against the excess a bed of parallel Richardson-Zaki columns with that spread would need.
if (!exists("dir")) dir = "."
set terminal pngcairo size 1300,480 font ",11"
set output dir."/heterogeneity.png"
set datafile separator ","
cases = "default width-4cm wall-accessible beads-1000"
phi0 = 0.428
set multiplot layout 1,2 title "Still CFD-DEM bed, U = 0.030 m/s: the voidage spread and the excess density (results/cfd-dem-homogeneity)"
set title "rms of the cells' voidage about the row mean"
set xlabel "height [mm]"; set ylabel "rms {/Symbol e}"
set xrange [0:140]; set yrange [0:0.12]
set key top left
plot for [c in cases] dir."/heterogeneity.csv" using 2:(strcol(1) eq c ? $4 : NaN) with lines lw 2 title c
set title "excess solid fraction: measured (solid), parallel-column estimate (dashed)"
set ylabel "{/Symbol f} - {/Symbol f}_0"
set yrange [-0.01:0.04]
plot for [k=1:words(cases)] dir."/heterogeneity.csv" using 2:(strcol(1) eq word(cases, k) ? $3 - phi0 : NaN) with lines lw 2 lc k title word(cases, k), \
     for [k=1:words(cases)] dir."/heterogeneity.csv" using 2:(strcol(1) eq word(cases, k) ? $5 : NaN) with lines lw 2 dt 2 lc k notitle, \
     0 with lines lc "black" notitle
unset multiplot
