# Seed Fig. 3: particle velocity vectors in a 1.5 cm x 1.0 cm window centred at height zc,
# frames 0.2 s apart. usage: gnuplot -e "dir='out/fig3'; outfile='fig3-velocity.png'; zc=0.05" fig3.gp
set datafile separator ","
set terminal pngcairo size 1400,420 font "DejaVu Sans,10"
set output outfile
set multiplot layout 1,4 title sprintf("CFD-DEM, U = 0.030 m/s vibrated: particle velocities in a 15 mm x 10 mm window at %.0f mm, frames 0.2 s apart (arrow 0.8 mm = 1 cm/s; red up, blue down)", 1e3*zc)
set size ratio -1
set xrange [2.5:17.5]
set yrange [1e3*zc-5:1e3*zc+5]
set xlabel "x [mm]"
set ylabel "z [mm]"
do for [k=0:3] {
  set title sprintf("t_0 + %.1f s", 0.2 * k)
  plot sprintf("%s/frame_%d.csv", dir, k) skip 2 using (1e3*$2):(1e3*$3):(0.5) with circles lc rgb "grey85" notitle, \
       sprintf("%s/frame_%d.csv", dir, k) skip 2 using (1e3*$2):(1e3*$3):(80*$4):(80*$5):($5 > 0 ? 7 : 3) with vectors head filled size 0.25,25 lw 1.5 lc variable notitle
}
unset multiplot
