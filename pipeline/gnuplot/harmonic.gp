# The forcing harmonic of the solid fraction versus height at the first superficial
# velocity: CFD-DEM (ensemble mean with its error bars) against the models, one row per
# forcing frequency, amplitude (log) and phase.
# Set above this body by voidwave pipeline (figures/harmonic.gp): rows, velocity and method
# (strings), bed_top [m], and the arrays row_title, dem, twofluid, global ("" = none).
set terminal pngcairo size 1300,330 * rows + 80 font 'DejaVu Sans,10'
set output 'harmonic.png'
set datafile separator ','
set datafile columnheaders
set multiplot layout rows,2 title 'forcing harmonic of the solid fraction, U = '.velocity. \
  ' m/s (DEM: ensemble mean +- error; models: '.method.' closures)'
set key top right
set xlabel 'height above the mean piston [m]'
# The bed only (above it the models' dilute layer has amplitudes of 1e-100), and the
# amplitude down to 1e-5 (the DEM's noise floor is ~1e-3).
set xrange [0:bed_top]
# A model's curve, column c of its profile file, appended to a plot command; none if f is "".
model(f, c, style, name) = f eq '' ? '' : \
  sprintf(", '%s' using 1:%d with lines %s title '%s'", f, c, style, name)
twofluid_style = "lw 2 lc rgb '#d95f02'"
global_style = "lw 2 dt 2 lc rgb '#1b9e77'"
do for [i = 1:rows] {
  set logscale y
  set format y '10^{%T}'
  set yrange [1e-5:1]
  set ylabel 'amplitude |X|'
  set title row_title[i]
  eval sprintf("plot '%s' using 1:2:4 with yerrorbars pt 7 ps 0.5 lc rgb '#303030' " . \
               "title 'CFD-DEM'", dem[i]) . model(twofluid[i], 2, twofluid_style, 'twofluid') . \
       model(global[i], 2, global_style, 'global linear')
  unset logscale y
  set format y '%g'
  set yrange [*:*]
  set ylabel 'phase [rad]'
  eval sprintf("plot '%s' using 1:3 with points pt 7 ps 0.5 lc rgb '#303030' " . \
               "title 'CFD-DEM'", dem[i]) . model(twofluid[i], 3, twofluid_style, 'twofluid') . \
       model(global[i], 3, global_style, 'global linear')
}
unset multiplot
