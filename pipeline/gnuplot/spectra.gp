# Welch spectra of the solid fraction at the lowest probe for the held-out case: CFD-DEM
# (member 0) against the twofluid model.
# Set above this body by voidwave pipeline (figures/spectra.gp): f_max [Hz], probe [m],
# velocity [m/s], frequency [Hz], method (strings), dem and twofluid (files; "" = none).
set terminal pngcairo size 900,500 font 'DejaVu Sans,10'
set output 'spectra.png'
set datafile separator ','
set datafile columnheaders
set logscale y
set xrange [0:3 * f_max]
set xlabel 'frequency [Hz]'
set ylabel 'PSD of the solid fraction [1/Hz]'
set title 'Welch spectra at '.probe.' m, U = '.velocity.' m/s, forced at '.frequency.' Hz'
eval sprintf("plot '%s' using 1:2 with linespoints pt 7 ps 0.4 lc rgb '#303030' " . \
             "title 'CFD-DEM (member 0)'", dem) . (twofluid eq '' ? '' : \
  sprintf(", '%s' using 1:2 with lines lw 2 lc rgb '#d95f02' title 'twofluid (%s)'", \
          twofluid, method))
