# Fitted P_p(phi) and mu_p(phi) with 1-sigma bands (x20 to be visible) beside the stress data:
# gnuplot closures.gp (after run.sh) -> closures.png
set terminal pngcairo size 1100,450 font ",10"
set output "closures.png"
set multiplot layout 1,2
set xlabel "solid fraction {/Symbol f}"
set key top left
set xrange [0.3:0.6]
set title "particle pressure P_p({/Symbol f}) [Pa]"
plot "out/stress_binned.dat" u 1:($2+$3) w p pt 7 ps 1 lc rgb "black" t "stress data, -{/Symbol s}_{zz} by {/Symbol f} bin (kinetic + contact)", \
     "" u 1:3 w p pt 6 lc rgb "gray" t "contact part", \
     "out/curves_stress.dat" u 1:($2-20*$3):($2+20*$3) w filledcurves fs transparent solid 0.3 lc rgb "red" t "stress fit, ±20{/Symbol s}", \
     "" u 1:2 w l lc rgb "red" t "", \
     "out/curves_waveform.dat" u 1:($2-20*$3):($2+20*$3) w filledcurves fs transparent solid 0.3 lc rgb "blue" t "waveform fit, ±20{/Symbol s}", \
     "" u 1:2 w l lc rgb "blue" t "", \
     "out/curves_response.dat" u 1:($2-20*$3):($2+20*$3) w filledcurves fs transparent solid 0.3 lc rgb "dark-green" t "response fit, ±20{/Symbol s}", \
     "" u 1:2 w l lc rgb "dark-green" t "", \
     0.2107*x/(0.64-x) w l dt 2 lc rgb "black" t "truth"
set title "particle viscosity {/Symbol m}_p({/Symbol f}) [Pa s]"
set yrange [0.9:1.1]
plot "out/curves_stress.dat" u 1:($4-20*$5):($4+20*$5) w filledcurves fs transparent solid 0.3 lc rgb "red" t "stress fit, ±20{/Symbol s}", \
     "" u 1:4 w l lc rgb "red" t "", \
     "out/curves_waveform.dat" u 1:($4-20*$5):($4+20*$5) w filledcurves fs transparent solid 0.3 lc rgb "blue" t "waveform, ±20{/Symbol s}", \
     "" u 1:4 w l lc rgb "blue" t "", \
     "out/curves_response.dat" u 1:($4-20*$5):($4+20*$5) w filledcurves fs transparent solid 0.3 lc rgb "dark-green" t "response, ±20{/Symbol s}", \
     "" u 1:4 w l lc rgb "dark-green" t "", \
     1.0 w l dt 2 lc rgb "black" t "truth"
unset multiplot
