# homogeneity.png from lateral.csv, vertical.csv and wall_layer.csv (profiles.py); run: gnuplot -e "dir='.'" homogeneity.gp
if (!exists("dir")) dir = "."
set terminal pngcairo size 1500,900 font ",11"
set output dir."/homogeneity.png"
set datafile separator ","
set key autotitle columnhead
cases = "default free-slip free-frictionless beads-500 beads-1000 added-mass-lift width-4cm dt-fluid-2.5e-4 dt-fluid-1e-4 cell-4mm sigma-3mm wall-accessible"
set multiplot layout 2,2 title "Still CFD-DEM bed, U = 0.030 m/s: time-mean profiles over 4 s (results/cfd-dem-homogeneity)"
set title "solid fraction across the channel (bed interior)"
set xlabel "x / channel width"; set ylabel "solid fraction"
set yrange [0.35:0.55]
set key bottom center font ",9"
plot for [c in cases] dir."/lateral.csv" using 3:(strcol(1) eq c ? $4 : NaN) with linespoints lw (strstrt("default width-4cm wall-accessible", c) > 0 ? 3 : 1) title c, \
     0.428 with lines dt 2 lc "black" title "Di Felice {/Symbol f}_0"
set title "superficial fluid flux across the channel"
set ylabel "{/Symbol e} w [m/s]"
set yrange [0:0.06]
plot for [c in cases] dir."/lateral.csv" using 3:(strcol(1) eq c ? $5 : NaN) with linespoints lw (strstrt("default width-4cm wall-accessible", c) > 0 ? 3 : 1) title c, \
     0.030 with lines dt 2 lc "black" title "U"
set title "solid fraction versus height (row means)"
set xlabel "height [mm]"; set ylabel "solid fraction"
set yrange [0.35:0.55]
set xrange [0:160]
plot for [c in cases] dir."/vertical.csv" using 2:(strcol(1) eq c ? $3 : NaN) with lines lw (strstrt("default width-4cm wall-accessible", c) > 0 ? 3 : 1) title c, \
     0.428 with lines dt 2 lc "black" title "Di Felice {/Symbol f}_0"
set title "beads' mean vertical velocity across the channel (the circulation)"
set xlabel "x / channel width"; set ylabel "bead v_z [mm/s]"
set yrange [*:*]; set xrange [0:1]
plot for [c in cases] dir."/wall_layer.csv" using 3:(strcol(1) eq c ? $6 : NaN) with lines lw (strstrt("default width-4cm wall-accessible", c) > 0 ? 3 : 1) title c, \
     0 with lines dt 2 lc "black" notitle
unset multiplot
