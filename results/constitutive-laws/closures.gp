# Fitted P_p(phi), mu_p(phi) of the three methods beside the stress data, and their
# deviation from the truth with 1-sigma uncertainty bands. `gnuplot closures.gp` after
# run.sh (reads out/) -> closures.png. Truth (scene.toml): P_p = 0.4214 phi/(0.64 - phi) Pa,
# mu_p = 1 Pa s.
set terminal pngcairo size 1500,450 font ",10"
set output "closures.png"
set datafile separator whitespace
truth(x) = 0.4214*x/(0.64-x)
set multiplot layout 1,3
set xlabel "solid fraction {/Symbol f}"
set key top left
set xrange [0.3:0.6]
set title "particle pressure P_p({/Symbol f}) [Pa] and the stress data"
plot "out/stress_samples.dat" u 1:2 w p pt 7 ps 0.2 lc rgb "#b0b0b0" t "-{/Symbol s}_{zz} samples (with the viscous part)", \
     "" u 1:3 w p pt 7 ps 0.2 lc rgb "#f0c0a0" t "contact part", \
     "out/curves_stress.dat" u 1:2 w l lc rgb "red" t "stress fit", \
     "out/curves_response.dat" u 1:2 w l lc rgb "dark-green" t "response fit", \
     "out/curves_waveform.dat" u 1:2 w l lc rgb "blue" t "waveform fit", \
     truth(x) w l lw 2 dt 2 lc rgb "black" t "truth"
set title "P_p fit / truth - 1, with 1{/Symbol s} bands"
set key top right
set yrange [-1:4]
rel(y) = 100*y
set format y "%g%%"
plot "out/curves_stress.dat" u 1:(rel(($2-$3)/truth($1)-1)):(rel(($2+$3)/truth($1)-1)) w filledcurves fs transparent solid 0.3 lc rgb "red" t "stress", \
     "" u 1:(rel($2/truth($1)-1)) w l lc rgb "red" t "", \
     "out/curves_response.dat" u 1:(rel(($2-$3)/truth($1)-1)):(rel(($2+$3)/truth($1)-1)) w filledcurves fs transparent solid 0.3 lc rgb "dark-green" t "response", \
     "" u 1:(rel($2/truth($1)-1)) w l lc rgb "dark-green" t "", \
     "out/curves_waveform.dat" u 1:(rel(($2-$3)/truth($1)-1)):(rel(($2+$3)/truth($1)-1)) w filledcurves fs transparent solid 0.3 lc rgb "blue" t "waveform", \
     "" u 1:(rel($2/truth($1)-1)) w l lc rgb "blue" t "", 0 w l dt 2 lc rgb "black" t ""
set yrange [-0.1:0.1]
set title "{/Symbol m}_p fit / truth - 1, with 1{/Symbol s} bands (truth 1 Pa s)"
plot "out/curves_stress.dat" u 1:(rel($4-$5-1)):(rel($4+$5-1)) w filledcurves fs transparent solid 0.3 lc rgb "red" t "stress", \
     "" u 1:(rel($4-1)) w l lc rgb "red" t "", \
     "out/curves_response.dat" u 1:(rel($4-$5-1)):(rel($4+$5-1)) w filledcurves fs transparent solid 0.3 lc rgb "dark-green" t "response", \
     "" u 1:(rel($4-1)) w l lc rgb "dark-green" t "", \
     "out/curves_waveform.dat" u 1:(rel($4-$5-1)):(rel($4+$5-1)) w filledcurves fs transparent solid 0.3 lc rgb "blue" t "waveform", \
     "" u 1:(rel($4-1)) w l lc rgb "blue" t "", 0 w l dt 2 lc rgb "black" t ""
unset multiplot
