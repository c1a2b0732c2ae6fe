# The stability map of the fitted model (classification and the forced wave's spatial
# growth rate over the two swept scene keys) with the CFD-DEM cases on it.
# Set above this body by voidwave pipeline (figures/map.gp): map (the map's CSV), method,
# x_key and y_key (the swept keys), cases (1: map-points.csv beside this script holds the
# DEM cases; 0: none).
set terminal pngcairo size 1400,560 font 'DejaVu Sans,10'
set output 'map.png'
set datafile separator ','
set datafile missing 'nan'
set datafile columnheaders
set multiplot layout 1,2 title 'stability of the uniform bed, '.method.' closures; '. \
  'DEM cases: circle = agree, cross = disagree (linear -Im k+ against DEM)'
set xlabel x_key noenhanced
set ylabel y_key noenhanced
set view map
# No growth rate anywhere (an ill-posed model's map): the growth panel is empty, with the
# colour range of a unit growth rate instead of none.
undefine STATS_*
stats map using 6 nooutput
lim = !exists("STATS_max") ? 1 : STATS_max > 0 ? 1.5 * STATS_max : abs(STATS_min)
if (!(lim > 0)) lim = 1
stats map using 1:2 nooutput
set xrange [STATS_min_x:STATS_max_x]
set yrange [STATS_min_y:STATS_max_y]
set title 'classification'
set palette maxcolors 5
set palette defined (0 '#9ecae1', 1 '#9ecae1', 1 '#fdae6b', 2 '#fdae6b', 2 '#de2d26', \
  3 '#de2d26', 3 '#969696', 4 '#969696', 4 '#ffffff', 5 '#ffffff')
set cbrange [-0.5:4.5]
set cbtics ('stable' 0, 'convective' 1, 'absolute' 2, 'ill-posed' 3, 'no uniform state' 4)
if (cases) {
  plot map using 1:2:3 with image notitle, \
    'map-points.csv' using 1:($5 > 0 ? $2 : 1/0) with points pt 6 ps 2 lw 2 lc rgb 'black' \
      title 'agree', \
    'map-points.csv' using 1:($5 > 0 ? 1/0 : $2) with points pt 2 ps 2 lw 2 lc rgb 'black' \
      title 'disagree'
} else {
  plot map using 1:2:3 with image notitle
}
set title 'spatial growth rate -Im k_+ [1/m] of the forced wave'
set palette maxcolors 0
set palette defined (-1 '#2166ac', 0 '#f7f7f7', 1 '#b2182b')
unset cbtics
set cbtics auto
set cbrange [-lim:lim]
if (cases) {
  plot map using 1:2:($6 < -lim ? -lim : $6) with image notitle, \
    'map-points.csv' using 1:2:(sprintf('%.3g', $3)) with labels offset 0,1 notitle, \
    'map-points.csv' using 1:2 with points pt 7 ps 1 lc rgb 'black' \
      title 'DEM case (label: DEM -Im k [1/m])'
} else {
  plot map using 1:2:($6 < -lim ? -lim : $6) with image notitle
}
unset multiplot
