# voidwave demo convective: the x-t diagram of log10 of the packet envelope (pulse = 0),
# with the edge rays z - z_source = v t of the linear theory (sigma(v) = 0) dashed: a wedge
# leaving the source (a: convective) or straddling it (b: absolute). Data: convective-xt.csv.
# Set above this body by voidwave demo (convective-xt.gp): x_low, x_high [m], end_time [s],
# floor_log, top_log, caption_a, caption_b, and the arrays rays_a, rays_b (the two edge-ray
# velocities of each panel [m/s]).
set terminal pngcairo size 1400,600
set output 'convective-xt.png'
set datafile separator ','
set datafile columnheaders
set xrange [x_low:x_high]
set yrange [0:end_time]
set cbrange [floor_log:top_log]
set xlabel 'z - z_{source} [m]'
set ylabel 't [s]'
set cblabel "log_{10} envelope of phi' (pulse = 0)"
set palette rgb 33,13,10
set multiplot layout 1,2
# The two rays from the source at t = 0 to t = end_time, as a data block.
set print $rays_of_a
print "z,t"
print "0,0"
print sprintf("%.9g,%.9g", rays_a[1] * end_time, end_time)
print "\n"
print "0,0"
print sprintf("%.9g,%.9g", rays_a[2] * end_time, end_time)
set print $rays_of_b
print "z,t"
print "0,0"
print sprintf("%.9g,%.9g", rays_b[1] * end_time, end_time)
print "\n"
print "0,0"
print sprintf("%.9g,%.9g", rays_b[2] * end_time, end_time)
unset print
set title sprintf("(a) %s\nedge rays (dashed) v = %.3g, %.3g m/s: both > 0, the wedge " . \
                  "leaves the source", caption_a, rays_a[1], rays_a[2])
plot 'convective-xt.csv' using 2:1:3 with image notitle, \
     $rays_of_a using 1:2 with lines lw 3 dt 2 lc rgb 'black' notitle
set title sprintf("(b) %s\nedge rays (dashed) v = %.3g, %.3g m/s: opposite signs, it " . \
                  "straddles the source", caption_b, rays_b[1], rays_b[2])
plot 'convective-xt.csv' using 2:1:4 with image notitle, \
     $rays_of_b using 1:2 with lines lw 3 dt 2 lc rgb 'black' notitle
unset multiplot
unset output
