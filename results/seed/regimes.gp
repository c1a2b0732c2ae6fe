# Regimes: amplitude of the 2 Hz harmonic of the solid fraction versus height, four cases.
# usage: gnuplot -e "dir='out'; outfile='regimes.png'" regimes.gp
set datafile separator ","
set terminal pngcairo size 900,600 font "DejaVu Sans,11"
set output outfile
set logscale y
set xlabel "height above the mean piston position [m]"
set ylabel "|{/Symbol f}_{2 Hz}| (forcing harmonic amplitude)"
set title "CFD-DEM seed beds: the forcing harmonic versus height (still beds: their 2 Hz noise)"
set key top right
plot dir."/u030-vibrated/harmonic_vs_height.csv" skip 2 using 1:3:5 with yerrorlines lw 2 pt 7 ps 0.5 title "U = 0.030, vibrated", \
     dir."/u018-vibrated/harmonic_vs_height.csv" skip 2 using 1:3:5 with yerrorlines lw 2 pt 5 ps 0.5 title "U = 0.018, vibrated", \
     dir."/u030-still/harmonic_vs_height.csv" skip 2 using 1:3 with lines lw 1 dt 2 title "U = 0.030, still", \
     dir."/u018-still/harmonic_vs_height.csv" skip 2 using 1:3 with lines lw 1 dt 3 title "U = 0.018, still"
