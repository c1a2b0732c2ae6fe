# Seed Fig. 4 and 5: phase-locked solid fraction and vertical particle velocity at the probe
# (mean and spread over the cycles) and their Welch spectra.
# usage: gnuplot -e "dir='out/u030-vibrated'; tag='0.050'; outfile='fig45-probe.png'" fig45.gp
set datafile separator ","
set terminal pngcairo size 1200,800 font "DejaVu Sans,10"
set output outfile
pa = sprintf("%s/phase_average_%sm.csv", dir, tag)
sp = sprintf("%s/spectrum_%sm.csv", dir, tag)
set multiplot layout 2,2 title sprintf("CFD-DEM, U = 0.030 m/s, A = 1.5 mm, f = 2 Hz: probe band at %s m", tag)
set xlabel "phase of the piston cycle [rad]"
set ylabel "solid fraction {/Symbol f}"
plot pa skip 2 using 1:2:3 with yerrorlines pt 7 ps 0.6 title "ensemble mean +- spread"
set ylabel "vertical particle velocity [m/s]"
plot pa skip 2 using 1:4:5 with yerrorlines pt 7 ps 0.6 lc rgb "red" title "ensemble mean +- spread"
set logscale y
set xlabel "frequency [Hz]"
set xrange [0:12]
set ylabel "PSD of {/Symbol f} [1/Hz]"
set arrow 1 from 2, graph 0 to 2, graph 1 nohead dt 2 lc rgb "grey50"
plot sp skip 2 using 1:2 with lines lw 2 title "Welch, Hann"
set ylabel "PSD of v [(m/s)^2/Hz]"
plot sp skip 2 using 1:3 with lines lw 2 lc rgb "red" title "Welch, Hann"
unset multiplot
