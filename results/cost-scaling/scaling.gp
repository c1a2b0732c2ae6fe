# CFD-DEM cost against bead count (taller beds at 2 cm width) and channel width (2, 4, 8 cm
# at the seed's bed height): gnuplot scaling.gp (beside scaling.csv) -> scaling.png
set datafile separator ","
set terminal pngcairo size 900,420 font ",10"
set output "scaling.png"
set multiplot layout 1,2
set logscale xy
set grid
set key top left
set xlabel "beads N"
set ylabel "wall s per simulated s (one thread)"
f(x) = a * x**b
a = 1e-3; b = 1
fit log(f(x)) "< grep '^beads' scaling.csv" using 2:(log($5)) via a, b
set title sprintf("cost: %.3g N^{%.2f}", a, b)
plot "< grep '^beads' scaling.csv" using 2:5 with points pt 7 ps 1.2 lc rgb "#1f4e9a" title "taller beds, 2 cm", \
     "< grep '^width' scaling.csv" using 2:5 with points pt 5 ps 1.2 lc rgb "#c03030" title "wider channel (4, 8 cm)", \
     f(x) with lines lc rgb "#1f4e9a" dt 2 title "fit (taller beds)"
unset logscale y
set logscale x
set ylabel "peak resident memory [MiB]"
set title "memory"
plot "< grep '^beads' scaling.csv" using 2:($9/1024) with linespoints pt 7 lc rgb "#1f4e9a" title "taller beds, 2 cm", \
     "< grep '^width' scaling.csv" using 2:($9/1024) with points pt 5 ps 1.2 lc rgb "#c03030" title "wider channel"
unset multiplot
