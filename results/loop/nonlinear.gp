# The seed's forcing (A = 1.5 mm, f = 2 Hz, U = 0.030 m/s): the 2 Hz harmonic of phi against
# height, CFD-DEM ensemble (seed grid, 4 members, member-scatter errors) and the physics tests
# (frictionless beads, free-slip fluid walls; 2 members each) against twofluid at the same
# forcing (stress closures, phi_max 0.64) analysed the same way.
# usage: gnuplot -e "dir='.'" nonlinear.gp   (nonlinear-*.csv from nonlinear.sh)
if (!exists("dir")) dir = '.'
set terminal pngcairo size 1300,500 font ",11"
set output dir.'/nonlinear.png'
set datafile separator ","
set datafile missing "nan"
set grid
set multiplot layout 1,2 title "A = 1.5 mm, f = 2 Hz, U = 0.030 m/s: forcing harmonic of {/Symbol f}, CFD-DEM (seed grid) against twofluid"
set xlabel "height above the mean piston z [cm]"
set xrange [0:14]
set ylabel "|X|"
set logscale y
set yrange [5e-4:0.5]
set key top right
dem = dir.'/nonlinear-dem.csv'
plot dem using ($1*100):3:5 with yerrorlines pt 7 ps 0.5 lc rgb "#303030" title "CFD-DEM, 4 members", \
     dir.'/nonlinear-frictionless.csv' using ($1*100):3:5 with yerrorlines pt 6 ps 0.5 lc rgb "#1f77b4" title "CFD-DEM frictionless, 2 members", \
     dir.'/nonlinear-free-slip.csv' using ($1*100):3:5 with yerrorlines pt 4 ps 0.5 lc rgb "#2ca02c" title "CFD-DEM free-slip walls, 2 members", \
     dir.'/nonlinear-still-noise.csv' using ($1*100):3 with lines dt 2 lc rgb "gray" title "still bed's 2 Hz noise of a 4-member mean", \
     dir.'/nonlinear-twofluid.csv' using ($1*100):3 with lines lw 2 lc rgb "#d95f02" title "twofluid (stress closures)"
unset logscale y
set autoscale y
set ylabel "phase of X, unwrapped upwards [rad]"
set key top left
plot dem using ($1*100):7 with points pt 7 ps 0.5 lc rgb "#303030" title "CFD-DEM", \
     dir.'/nonlinear-frictionless.csv' using ($1*100):7 with points pt 6 ps 0.5 lc rgb "#1f77b4" title "frictionless", \
     dir.'/nonlinear-free-slip.csv' using ($1*100):7 with points pt 4 ps 0.5 lc rgb "#2ca02c" title "free-slip walls", \
     dir.'/nonlinear-twofluid.csv' using ($1*100):7 with lines lw 2 lc rgb "#d95f02" title "twofluid"
unset multiplot
