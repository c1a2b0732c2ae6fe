# Seed Fig. 2: four snapshots 0.05 s apart of the vibrated U = 0.030 m/s bed, 2 cm x 16 cm.
# usage: gnuplot -e "dir='out/fig2'; outfile='fig2-snapshots.png'" fig2.gp
set datafile separator ","
set terminal pngcairo size 900,1100 font "DejaVu Sans,10"
set output outfile
set multiplot layout 1,4 title "CFD-DEM, U = 0.030 m/s, A = 1.5 mm, f = 2 Hz: snapshots 0.05 s apart (colour: vertical velocity)"
set size ratio -1
set xrange [0:20]
set yrange [-2:160]
set cbrange [-0.05:0.05]
set palette defined (-1 "blue", 0 "grey80", 1 "red")
unset colorbox
set style fill solid 1.0 noborder
set xlabel "x [mm]"
do for [k=0:3] {
  if (k == 0) { set ylabel "z [mm]" } else { unset ylabel; set format y "" }
  set title sprintf("t_0 + %.2f s", 0.05 * k)
  plot sprintf("%s/frame_%d.csv", dir, k) skip 2 using (1e3*$2):(1e3*$3):(0.5):5 with circles lc palette notitle
}
unset multiplot
