# Particle dispersion of every member: mean-square displacement relative to the bed's centre of mass.
# usage: gnuplot -e "grid='seed'; dir='out/ensemble/seed/u030-vibrated'; n=4; outfile='dispersion.png'" dispersion-members.gp
set datafile separator ","
set terminal pngcairo size 800,600 font "DejaVu Sans,11"
set output outfile
set logscale xy
set xlabel "lag {/Symbol t} [s]"
set ylabel "mean-square displacement [m^2]"
set title sprintf("CFD-DEM on the %s grid, U = 0.030 m/s vibrated: particle dispersion, %d members", grid, n)
set key top left font ",9"
f(k) = sprintf("%s/m%d/analysis/dispersion.csv", dir, k)
plot for [k=1:n] f(k) skip 2 using 1:2 with linespoints pt 7 ps 0.4 lc rgb "#1f77b4" title (k == 1 ? "horizontal" : ""), \
     for [k=1:n] f(k) skip 2 using 1:3 with linespoints pt 5 ps 0.4 lc rgb "#d62728" title (k == 1 ? "vertical" : ""), \
     1e-4*x lw 1 dt 2 lc rgb "grey40" title "slope 1 (diffusive)", 1e-3*x**2 lw 1 dt 3 lc rgb "grey40" title "slope 2 (ballistic)"
