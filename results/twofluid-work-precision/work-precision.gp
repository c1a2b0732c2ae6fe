# Error against run time, log-log, one series per method (from voidwave.csv and scipy.csv).
# usage: gnuplot -e "outdir='results/twofluid-work-precision'" work-precision.gp
set datafile separator ","
set terminal pngcairo size 1000,700 font "DejaVu Sans,11"
set output outdir."/work-precision.png"
set logscale xy
set format y "10^{%L}"
set xlabel "wall time [s] (median, one core)"
set ylabel "relative L2 error of {/Symbol f} at t = 10 s"
set title "1D two-fluid model, anchor benchmark case (U = 0.03 m/s, P' = 3 Pa, {/Symbol m}_p = 1 Pa s, L = 5 cm)"
set grid
set key outside right
vw = outdir."/voidwave.csv"
sp = outdir."/scipy.csv"
sel(m, s) = (strcol(1) eq m && strcol(2) eq s) ? column(7) : NaN
plot vw using 5:(sel("cvode-bdf","central4")) with points pt 7 ps 1.2 title "voidwave CVODE BDF, central4", \
     vw using 5:(sel("cvode-bdf","muscl")) with points pt 5 ps 1.2 title "voidwave CVODE BDF, muscl", \
     vw using 5:(sel("arkode-imex","central4")) with points pt 9 ps 1.2 title "voidwave ARKODE IMEX, central4", \
     vw using 5:(sel("arkode-erk","central4")) with points pt 11 ps 1.2 title "voidwave ARKODE explicit, central4", \
     sp using 6:(strcol(1) eq "BDF" ? column(13) : NaN) with points pt 13 ps 1.2 title "scipy BDF, central (anchor)", \
     1e-4 with lines dt 2 lc rgb "gray" title "1e-4"
