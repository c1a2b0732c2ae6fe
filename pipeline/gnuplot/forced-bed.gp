# voidwave demo forced-bed: space-time diagrams of the solid fraction phi(z, t) of the
# piston-forced two-fluid bed, one panel per superficial velocity.
# Set above this body by voidwave demo (forced-bed.gp): the arrays spacetime (each run's
# analysis/spacetime.csv), panel_title, y_max [m], cb_low and cb_high (the colour range).
set datafile separator ','
set datafile columnheaders
set terminal pngcairo size 1400,600
set output 'forced-bed.png'
set multiplot layout 1,|spacetime|
set view map
set xlabel 't [s]'
set ylabel 'height above the mean piston position [m]'
set cblabel 'solid fraction'
set palette rgb 33,13,10
do for [i = 1:|spacetime|] {
  set yrange [0:y_max[i]]
  set cbrange [cb_low[i]:cb_high[i]]
  set title panel_title[i]
  splot spacetime[i] using 1:2:3 with pm3d notitle
}
unset multiplot
