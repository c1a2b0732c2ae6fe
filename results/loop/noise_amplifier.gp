# The still bed as a noise amplifier: DEM transfer function against the linear k+(f).
# usage: gnuplot -e "csv='noise-amplifier-seed.csv'; png='noise-amplifier.png'" noise_amplifier.gp
if (!exists("csv")) csv = 'noise-amplifier-seed.csv'
if (!exists("png")) png = 'noise-amplifier.png'
set terminal pngcairo size 1500,500 font ",11"
set output png
set datafile separator ","
set datafile missing "nan"
set key top left
set xlabel "frequency f [Hz]"
set xrange [0.4:5.1]
set grid
set multiplot layout 1,3 title "Still seed bed (U = 0.030 m/s, ".(exists("grid") ? grid : "seed")." grid) as a noise amplifier, 2-4 cm; DEM: pooled segments, jackknife over members; open symbols: coherence < 0.6"
set ylabel "coherence {/Symbol g}^2 of 2 and 4 cm"
set yrange [0:1]
plot csv using 1:2 every ::1 with linespoints pt 7 lc rgb "#1f77b4" title "DEM", \
     0.6 with lines dt 2 lc rgb "gray" title "0.6"
set ylabel "spatial growth -Im k [1/m]"
set yrange [-60:60]
plot csv using 1:($2 >= 0.6 ? $3 : 1/0):4 every ::1 with yerrorbars pt 7 lc rgb "#1f77b4" title "DEM ({/Symbol g}^2 >= 0.6)", \
     csv using 1:($2 < 0.6 ? $3 : 1/0):4 every ::1 with yerrorbars pt 6 lc rgb "#9ecae1" title "DEM ({/Symbol g}^2 < 0.6)", \
     csv using 1:10 every ::1 with lines lw 2 lc rgb "#d62728" title "linear k+, WKB on the measured {/Symbol f}(z)", \
     csv using 1:12 every ::1 with lines dt 2 lw 2 lc rgb "#ff9896" title "linear k+, uniform bed"
set ylabel "phase speed c = 2{/Symbol p}f / Re k [m/s]"
set yrange [0:0.12]
plot csv using 1:($2 >= 0.6 ? $5 : 1/0):6 every ::1 with yerrorbars pt 7 lc rgb "#1f77b4" title "DEM ({/Symbol g}^2 >= 0.6)", \
     csv using 1:($2 < 0.6 ? $5 : 1/0):6 every ::1 with yerrorbars pt 6 lc rgb "#9ecae1" title "DEM ({/Symbol g}^2 < 0.6)", \
     csv using 1:11 every ::1 with lines lw 2 lc rgb "#d62728" title "linear, WKB", \
     csv using 1:13 every ::1 with lines dt 2 lw 2 lc rgb "#ff9896" title "linear, uniform"
unset multiplot
