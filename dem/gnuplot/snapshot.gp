# One PNG snapshot of a DEM run (dem.png_interval, run_outputs.cpp): the particles as
# circles coloured by speed, the piston as a line. Set above this body by voidwave dem:
# width, height (pixels), output (the PNG), x_max, z_min, z_max and piston [mm], time [s];
# the particles (x z r [mm], speed [m/s]) follow the script on gnuplot's input.
set terminal pngcairo size width,height
set output output
set size ratio -1
set xrange [0:x_max]
set yrange [z_min:z_max]
set xlabel 'x [mm]'
set ylabel 'z [mm]'
set title sprintf('t = %.4f s', time)
set cblabel 'speed [m/s]'
set style fill solid 1.0 noborder
set arrow from 0,piston to x_max,piston nohead lw 2 lc rgb 'black'
plot '-' using 1:2:3:4 with circles lc palette notitle
