# Space-time diagram of the solid fraction from a `voidwave twofluid` run (fields.csv), and
# the probe signal at 5 cm. usage: gnuplot -e "dir='out'; outfile='spacetime.png'" spacetime.gp
set datafile separator ","
set datafile columnheaders
set terminal pngcairo size 1200,800 font "DejaVu Sans,11"
set output outfile
set multiplot layout 2,1
set view map
set xlabel "t [s]"
set ylabel "height above the mean piston position [m]"
set yrange [0:0.2]
set cbrange [0.3:0.6]
set cblabel "solid fraction {/Symbol f}"
set palette rgb 33,13,10
set title "1D two-fluid model, seed scene (U = 0.030 m/s, A = 1.5 mm, f = 2 Hz): dense bands travel up"
splot dir."/fields.csv" using 1:2:3 with pm3d notitle
unset view
set autoscale y
set ylabel "{/Symbol f} at 5 cm"
set title "probe at 5 cm above the mean piston position"
plot dir."/probes.csv" using 1:3 with lines lw 1.5 notitle
unset multiplot
