# The held-out loop (issue 17 part 3): each model's 2 Hz growth and phase speed beside the
# DEM ensemble's, whose band is its mean +- 2 member-scatter errors (the goal's tolerance
# where it exceeds 20 % / 10 %).   usage: gnuplot -e "dir='results/loop'" results/loop/held_out.gp
if (!exists("dir")) dir = 'results/loop'
csv = dir.'/held-out.csv'
set datafile separator ','
set terminal pngcairo size 1100,450 font ',10'
set output dir.'/held-out.png'
set multiplot layout 1,2 title 'Held-out 2 Hz, A = 0.5 mm, U = 0.030 m/s, seed grid: fits on 1 Hz and 3 Hz members'
stats csv using 4 every ::1::1 nooutput name 'G'
stats csv using 5 every ::1::1 nooutput name 'GE'
stats csv using 7 every ::1::1 nooutput name 'C'
stats csv using 8 every ::1::1 nooutput name 'CE'
stats csv using 6 nooutput name 'GM'
stats csv using 9 nooutput name 'CM'
lo(a, b) = a < b ? a : b
hi(a, b) = a > b ? a : b
set xtics rotate by 35 right
set grid ytics
set key below
set xrange [-0.7:8.7]
set ylabel '-Im k at 2 Hz [1/m]'
glo = lo(GM_min, G_max - 2*GE_max); ghi = hi(GM_max, G_max + 2*GE_max)
set yrange [glo - 0.1*(ghi - glo) : ghi + 0.1*(ghi - glo)]
set object 1 rect from -0.7, G_max - 2*GE_max to 8.7, G_max + 2*GE_max fc rgb '#dddddd' fs solid 0.6 behind
plot csv using 0:6:xtic(sprintf('%s/%s', strcol(2), strcol(3))) skip 2 with points pt 7 ps 1.5 lc rgb '#1f77b4' title 'model', \
     G_max with lines lw 2 lc rgb 'black' title sprintf('DEM %.1f +- %.1f (band: 2 errors)', G_max, GE_max)
unset object 1
set ylabel 'phase speed at 2 Hz [m/s]'
clo = lo(CM_min, C_max - 2*CE_max); chi = hi(CM_max, C_max + 2*CE_max)
set yrange [clo - 0.1*(chi - clo) : chi + 0.1*(chi - clo)]
set object 2 rect from -0.7, C_max - 2*CE_max to 8.7, C_max + 2*CE_max fc rgb '#dddddd' fs solid 0.6 behind
plot csv using 0:9:xtic(sprintf('%s/%s', strcol(2), strcol(3))) skip 2 with points pt 7 ps 1.5 lc rgb '#d62728' title 'model', \
     C_max with lines lw 2 lc rgb 'black' title sprintf('DEM %.3f +- %.3f', C_max, CE_max)
unset multiplot
