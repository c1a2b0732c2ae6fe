# Particle dispersion: mean-square displacement relative to the bed's centre of mass.
# usage: gnuplot -e "file='out/u030-vibrated/dispersion.csv'; outfile='dispersion.png'" dispersion.gp
set datafile separator ","
set terminal pngcairo size 800,600 font "DejaVu Sans,11"
set output outfile
set logscale xy
set xlabel "lag {/Symbol t} [s]"
set ylabel "mean-square displacement [m^2]"
set title "CFD-DEM, U = 0.030 m/s vibrated: particle dispersion"
set key top left
plot file skip 2 using 1:2 with linespoints pt 7 ps 0.5 title "horizontal", \
     file skip 2 using 1:3 with linespoints pt 5 ps 0.5 title "vertical", \
     1e-4*x lw 1 dt 2 lc rgb "grey40" title "slope 1 (diffusive)", 1e-3*x**2 lw 1 dt 3 lc rgb "grey40" title "slope 2 (ballistic)"
