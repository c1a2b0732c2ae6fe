# Regimes from ensembles: the 2 Hz harmonic of the solid fraction versus height, four cases,
# each the complex mean over its members with the error per component from their scatter.
# usage: gnuplot -e "grid='seed'; dir='out/ensemble/seed'; outfile='regimes.png'" regimes-ensemble.gp
set datafile separator ","
set terminal pngcairo size 900,600 font "DejaVu Sans,11"
set output outfile
set logscale y
set xlabel "height above the mean piston position [m]"
set ylabel "|{/Symbol f}_{2 Hz}| (forcing harmonic amplitude)"
set title "CFD-DEM seed beds on the ".grid." grid: the 2 Hz harmonic versus height (ensemble mean +- member scatter)"
set key top right
e(c) = sprintf("%s/%s/ensemble/ensemble_harmonic_vs_height.csv", dir, c)
plot e("u030-vibrated") skip 2 using 1:3:5 with yerrorlines lw 2 pt 7 ps 0.5 title "U = 0.030, vibrated", \
     e("u018-vibrated") skip 2 using 1:3:5 with yerrorlines lw 2 pt 5 ps 0.5 title "U = 0.018, vibrated", \
     e("u030-still") skip 2 using 1:3:5 with yerrorlines lw 1 dt 2 pt 1 ps 0.4 title "U = 0.030, still (its 2 Hz noise)", \
     e("u018-still") skip 2 using 1:3:5 with yerrorlines lw 1 dt 3 pt 2 ps 0.4 title "U = 0.018, still (its 2 Hz noise)"
