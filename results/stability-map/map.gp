# Draws a voidwave stability map (map.csv from `voidwave stability map`).
# usage: gnuplot -e "datafile='out/map.csv'; outfile='map.png'; xlab='U [m/s]'; ylab='f [Hz]'; title='...'" map.gp
# Left: classification of the uniform bed. Right: spatial growth rate -Im k+ of the forced
# wave at the forcing frequency (positive: amplified while travelling up), with contours.
if (!exists("xlab")) xlab = "x"
if (!exists("ylab")) ylab = "y"
if (!exists("title")) title = ""
set datafile separator ","
set datafile missing "nan"
set datafile columnheaders
set terminal pngcairo size 1650,640 font "DejaVu Sans,11"
set output outfile
set multiplot layout 1,2 title title font ",13"

set xlabel xlab
set ylabel ylab
set view map
set tics out
stats datafile using 1:2 nooutput
set xrange [STATS_min_x:STATS_max_x]
set yrange [STATS_min_y:STATS_max_y]
set lmargin 10
set rmargin 26

# --- classification: 0 stable, 1 convective, 2 absolute, 3 ill-posed, 4 no uniform state
set title "classification (PHYSICS.md §6)"
set palette maxcolors 5
set palette defined (0 "#9ecae1", 1 "#9ecae1", 1 "#fdae6b", 2 "#fdae6b", 2 "#de2d26", 3 "#de2d26", 3 "#969696", 4 "#969696", 4 "#ffffff", 5 "#ffffff")
set cbrange [-0.5:4.5]
set cbtics ("stable" 0, "convective" 1, "absolute" 2, "ill-posed" 3, "no uniform state" 4)
plot datafile using 1:2:3 with image notitle

# --- spatial growth rate at the forcing frequency
set title "spatial growth rate -Im k_+ [1/m] of the forced wave"
unset cbtics
set cbtics auto
set autoscale cb
set palette defined (-1 "#2166ac", 0 "#f7f7f7", 1 "#b2182b")
set palette maxcolors 0
# Colour range symmetric about 0 and set by the largest amplification, so that growth is
# visible; stronger damping (high f) saturates at the blue end.
stats datafile using 6 nooutput
lim = STATS_max > 0 ? 1.5 * STATS_max : abs(STATS_min)
set cbrange [-lim:lim]
set cblabel "-Im k_+ [1/m] (blue below -".sprintf("%.3g", lim)." saturated)"
# pm3d colours and contour lines in one splot (view map): the contour table of gnuplot
# is whitespace-separated and cannot be read back under the CSV separator.
# Damping beyond -lim is clipped to -lim so that pm3d keeps those quadrangles.
set pm3d map
set contour base
set cntrparam levels incremental 0, lim / 6.0, lim
unset clabel
splot datafile using 1:2:($6 < -lim ? -lim : $6) with pm3d notitle, \
      datafile using 1:2:($6) with lines lc rgb "#202020" nosurface notitle
unset multiplot
