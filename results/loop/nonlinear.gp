# The seed's forcing (A = 1.5 mm, f = 2 Hz, U = 0.030 m/s): the 2 Hz harmonic of phi against
# height, CFD-DEM ensemble (seed grid, 4 members, member-scatter errors) and the physics tests
# (frictionless beads, free-slip fluid walls; 2 members each) against twofluid at the same
# forcing (stress closures, phi_max 0.64) analysed the same way.
# Third panel: A = 0.5 mm, inside the linear regime (ladder/), against twofluid and the global
# linear response at the same forcing.
# usage: gnuplot -e "dir='.'" nonlinear.gp   (nonlinear-*.csv from nonlinear.py, README.md)
if (!exists("dir")) dir = '.'
set terminal pngcairo size 1900,520 font ",11"
set output dir.'/nonlinear.png'
set datafile separator ","
set datafile missing "nan"
set grid
set multiplot layout 1,3 title "f = 2 Hz, U = 0.030 m/s: forcing harmonic of {/Symbol f}, CFD-DEM (seed grid) against twofluid and the global linear response (stress closures, {/Symbol f}_{max} 0.64)"
set xlabel "height above the mean piston z [cm]"
set xrange [0:14]
set ylabel "|X|"
set logscale y
set yrange [5e-4:0.5]
set key top right
dem = dir.'/nonlinear-dem.csv'
set title "A = 1.5 mm (the seed's forcing, nonlinear)"
plot dem using ($1*100):3:5 with yerrorlines pt 7 ps 0.5 lc rgb "#303030" title "CFD-DEM, 4 members", \
     dir.'/nonlinear-frictionless.csv' using ($1*100):3:5 with yerrorlines pt 6 ps 0.5 lc rgb "#1f77b4" title "CFD-DEM frictionless, 2 members", \
     dir.'/nonlinear-free-slip.csv' using ($1*100):3:5 with yerrorlines pt 4 ps 0.5 lc rgb "#2ca02c" title "CFD-DEM free-slip walls, 2 members", \
     dir.'/nonlinear-still-noise.csv' using ($1*100):3 with lines dt 2 lc rgb "gray" title "still bed's 2 Hz noise of a 4-member mean", \
     dir.'/nonlinear-twofluid.csv' using ($1*100):3 with lines lw 2 lc rgb "#d95f02" title "twofluid (stress closures)"
unset logscale y
set autoscale y
set title "A = 1.5 mm: phase"
set ylabel "phase of X, unwrapped upwards [rad]"
set key top left
plot dem using ($1*100):7 with points pt 7 ps 0.5 lc rgb "#303030" title "CFD-DEM", \
     dir.'/nonlinear-frictionless.csv' using ($1*100):7 with points pt 6 ps 0.5 lc rgb "#1f77b4" title "frictionless", \
     dir.'/nonlinear-free-slip.csv' using ($1*100):7 with points pt 4 ps 0.5 lc rgb "#2ca02c" title "free-slip walls", \
     dir.'/nonlinear-twofluid.csv' using ($1*100):7 with lines lw 2 lc rgb "#d95f02" title "twofluid"
set title "A = 0.5 mm (inside the linear regime)"
set logscale y
set yrange [1:1000]
set ylabel "|X|/A [1/m]"
set key top right
plot dir.'/nonlinear-dem-a0.50mm.csv' using ($1*100):($3/5e-4):($5/5e-4) with yerrorlines pt 7 ps 0.5 lc rgb "#303030" title "CFD-DEM, 4 members", \
     dir.'/nonlinear-twofluid-a0.50mm.csv' using ($1*100):($3/5e-4) with lines lw 2 lc rgb "#d95f02" title "twofluid", \
     dir.'/nonlinear-global-a0.50mm.csv' using ($1*100):($3/5e-4) with lines lw 2 dt 2 lc rgb "#1b9e77" title "global linear response"
unset multiplot
