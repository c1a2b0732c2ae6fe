# The three fits on the CFD-DEM seed bed (U = 0.030 m/s, 1 and 3 Hz runs) beside the DEM
# stress: `python3 curves-dem.py FITS FORCED u030 data && gnuplot closures-dem.gp`.
set terminal pngcairo size 1300,480 font ",10"
set output "closures-dem.png"
set datafile separator whitespace
set multiplot layout 1,2 title "fits on CFD-DEM, U = 0.030 m/s (1 and 3 Hz runs), 1{/Symbol s} bands (delta method on the Ceres covariance)"
set xlabel "solid fraction {/Symbol f}"
set key top left
set xrange [0.3:0.6]
set yrange [0:*]
set title "particle pressure P_p({/Symbol f}) [Pa] and the DEM stress"
plot "data/stress-u030.dat" u 1:2 w p pt 7 ps 0.2 lc rgb "#b0b0b0" t "-{/Symbol s}_{zz} samples (kinetic + contact)", \
     "" u 1:3 w p pt 7 ps 0.2 lc rgb "#f0c0a0" t "contact part", \
     for [m in "stress response waveform"] "data/curves-u030-".m.".dat" u 1:($2-$3):($2+$3) w filledcurves fs transparent solid 0.3 lc rgb (m eq "stress" ? "red" : m eq "response" ? "dark-green" : "blue") notitle, \
     for [m in "stress response waveform"] "data/curves-u030-".m.".dat" u 1:2 w l lw 2 lc rgb (m eq "stress" ? "red" : m eq "response" ? "dark-green" : "blue") t m." fit"
set title "particle viscosity {/Symbol m}_p [Pa s] (constant family)"
set yrange [0:*]
plot for [m in "stress response waveform"] "data/curves-u030-".m.".dat" u 1:($4-$5):($4+$5) w filledcurves fs transparent solid 0.3 lc rgb (m eq "stress" ? "red" : m eq "response" ? "dark-green" : "blue") notitle, \
     for [m in "stress response waveform"] "data/curves-u030-".m.".dat" u 1:4 w l lw 2 lc rgb (m eq "stress" ? "red" : m eq "response" ? "dark-green" : "blue") t m." fit"
unset multiplot
