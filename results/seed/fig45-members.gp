# Seed Fig. 4 and 5 from an ensemble: the phase-locked solid fraction and vertical particle
# velocity at the probe (each member's average over its cycles) and the members' Welch spectra.
# usage: gnuplot -e "dir='out/ensemble/seed/u030-vibrated'; n=4; tag='0.050'; grid='seed'; outfile='fig45-probe.png'" fig45-members.gp
set datafile separator ","
set terminal pngcairo size 1200,800 font "DejaVu Sans,10"
set output outfile
pa(k) = sprintf("%s/m%d/analysis/phase_average_%sm.csv", dir, k, tag)
sp(k) = sprintf("%s/m%d/analysis/spectrum_%sm.csv", dir, k, tag)
set multiplot layout 2,2 title sprintf("CFD-DEM on the %s grid, U = 0.030 m/s, A = 1.5 mm, f = 2 Hz: probe band at %s m, %d independent members", grid, tag, n)
set key top right font ",8"
set xlabel "phase of the piston cycle [rad]"
set ylabel "solid fraction {/Symbol f}"
plot for [k=1:n] pa(k) skip 2 using 1:2 with linespoints pt 7 ps 0.5 title sprintf("member %d", k)
set ylabel "vertical particle velocity [m/s]"
plot for [k=1:n] pa(k) skip 2 using 1:4 with linespoints pt 7 ps 0.5 title sprintf("member %d", k)
set logscale y
set xlabel "frequency [Hz]"
set xrange [0:12]
set ylabel "PSD of {/Symbol f} [1/Hz]"
set arrow 1 from 2, graph 0 to 2, graph 1 nohead dt 2 lc rgb "grey50"
plot for [k=1:n] sp(k) skip 2 using 1:2 with lines lw 1.5 title sprintf("member %d", k)
set ylabel "PSD of v [(m/s)^2/Hz]"
plot for [k=1:n] sp(k) skip 2 using 1:3 with lines lw 1.5 title sprintf("member %d", k)
unset multiplot
