# Space-time diagram of the solid fraction (slabs of 2 mm), from analysis/spacetime.csv.
# usage: gnuplot -e "file='out/u030-vibrated/spacetime.csv'; outfile='spacetime.png'" spacetime.gp
set datafile separator ","
set terminal pngcairo size 1200,600 font "DejaVu Sans,11"
set output outfile
set view map
set xlabel "t [s] (since the piston started)"
set ylabel "height [m]"
set yrange [0:0.16]
set xrange [4:8]
set cbrange [0.3:0.62]
set cblabel "solid fraction {/Symbol f}"
set palette rgb 33,13,10
set title "CFD-DEM, U = 0.030 m/s, A = 1.5 mm, f = 2 Hz: solid fraction versus height and time"
splot file skip 2 using 1:2:3 with pm3d notitle
