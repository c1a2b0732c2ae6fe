# results/import-lammps: LAMMPS (imported) and voidwave dem, the same bed (README.md).
set terminal pngcairo size 1500,480 font ",11"
set output 'import-lammps.png'
set datafile separator ','
set multiplot layout 1,3
set key top right
set title 'settled bed: {/Symbol f}(z), W = d slabs of 2 mm'
set xlabel '{/Symbol f}'
set ylabel 'z [mm]'
set xrange [0:0.7]
plot 'data/settled_profile.csv' using 2:($1*1e3) with linespoints pt 7 ps 0.6 lc rgb '#1f77b4' title 'LAMMPS (imported)', \
     '' using 3:($1*1e3) with linespoints pt 5 ps 0.6 lc rgb '#d62728' title 'voidwave dem'
set title 'vibrated bed (A = 1 mm, f = 20 Hz): -{/Symbol s}_{zz} per slab and frame'
set xlabel '{/Symbol f}'
set ylabel '-{/Symbol s}_{zz} [Pa]'
set xrange [0:0.7]
set yrange [*:*]
plot '< grep ^lammps data/stress_samples.csv' using 4:5 with points pt 7 ps 0.3 lc rgb '#1f77b4' title 'LAMMPS (imported)', \
     '< grep ^voidwave data/stress_samples.csv' using 4:5 with points pt 5 ps 0.3 lc rgb '#d62728' title 'voidwave dem'
set title 'stress fit P_p({/Symbol f}) +- 1 standard error'
set ylabel 'P_p [Pa]'
set style fill transparent solid 0.25 noborder
plot 'data/fits.csv' using 1:($2-$3):($2+$3) with filledcurves lc rgb '#1f77b4' notitle, \
     '' using 1:2 with lines lw 2 lc rgb '#1f77b4' title 'LAMMPS (imported)', \
     '' using 1:($4-$5):($4+$5) with filledcurves lc rgb '#d62728' notitle, \
     '' using 1:4 with lines lw 2 lc rgb '#d62728' title 'voidwave dem'
unset multiplot
