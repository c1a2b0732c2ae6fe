# The wave statistics of every sensitivity run with their errors (block bootstrap over whole
# cycles of each 10-cycle run, `voidwave analyze`), one point per run.
# usage: gnuplot -e "file='sensitivity.csv'; outfile='sensitivity.png'" sensitivity.gp
set datafile separator ","
set datafile columnheaders
set terminal pngcairo size 1200,900 font "DejaVu Sans,10"
set output outfile
set multiplot layout 3,1 title "CFD-DEM sensitivity, seed scene U = 0.030 m/s vibrated (fine grid), 10 cycles per run; seed2: a second realisation; error bars: block bootstrap"
set xtics rotate by -25 font ",9"
set grid ytics
set offsets 0.5, 0.5, 0, 0
set ylabel "-Im k of the 2 Hz harmonic [1/m]"
plot file using 0:"spatial_growth":"spatial_growth_error":xtic(1) with yerrorbars pt 7 ps 1 lc rgb "#1f77b4" notitle
set ylabel "2 Hz phase speed [m/s]"
set yrange [0:0.3]
plot file using 0:"phase_speed":"phase_speed_error":xtic(1) with yerrorbars pt 7 ps 1 lc rgb "#d62728" notitle
set yrange [*:*]
set ylabel "band speed (ridges) [m/s]"
plot file using 0:"band_speed":"band_speed_error":xtic(1) with yerrorbars pt 7 ps 1 lc rgb "#2ca02c" notitle
unset multiplot
