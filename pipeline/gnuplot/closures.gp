# The fitted closures P_p(phi) and mu_p(phi) with their 1-sigma bands (the delta method on
# the Ceres covariance), one colour per fit method.
# Set above this body by voidwave pipeline (figures/closures.gp): the array method (the fits
# that converged; closures-METHOD.csv beside this script holds each one's table).
set terminal pngcairo size 1200,480 font 'DejaVu Sans,10'
set output 'closures.png'
set datafile separator ','
set datafile columnheaders
set multiplot layout 1,2 title 'fitted closures on the CFD-DEM runs (held-out frequency excluded)'
set xlabel 'solid fraction {/Symbol f}'
set key top left
array colour[3] = ['#1b9e77', '#d95f02', '#7570b3']
# Bands first, then the lines over them.
set ylabel 'P_p [Pa]'
set title 'particle pressure'
plot for [i = 1:|method|] 'closures-'.method[i].'.csv' using 1:($2-$3):($2+$3) \
       with filledcurves fs transparent solid 0.25 lc rgb colour[(i - 1) % 3 + 1] notitle, \
     for [i = 1:|method|] 'closures-'.method[i].'.csv' using 1:2 \
       with lines lw 2 lc rgb colour[(i - 1) % 3 + 1] title method[i]
set ylabel '{/Symbol m}_p [Pa s]'
set title 'particle viscosity'
plot for [i = 1:|method|] 'closures-'.method[i].'.csv' using 1:($4-$5):($4+$5) \
       with filledcurves fs transparent solid 0.25 lc rgb colour[(i - 1) % 3 + 1] notitle, \
     for [i = 1:|method|] 'closures-'.method[i].'.csv' using 1:4 \
       with lines lw 2 lc rgb colour[(i - 1) % 3 + 1] title method[i]
unset multiplot
