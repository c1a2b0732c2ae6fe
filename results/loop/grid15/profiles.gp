# Mean phi(z) of the still U = 0.030 m/s bed on three fluid grids (4 members each; W-slab phi,
# 2 mm slabs): does the seed grid's layering follow its cell faces?
# usage: gnuplot profiles.gp   (in results/loop/grid15/)
set terminal pngcairo size 1300,520 font ",11"
set output 'profiles.png'
set datafile separator ","
set grid ytics
set xlabel "height above the piston z [cm]"
set ylabel "time- and member-mean {/Symbol f}"
set xrange [0:14]
set yrange [0:0.65]
set key bottom left opaque
set title "Still bed, U = 0.030 m/s: mean {/Symbol f}(z), 4 members per grid; thin lines: cell faces (red 10 mm, blue 15 mm)"
do for [k=1:13] { set arrow from k, graph 0 to k, graph 1 nohead lc rgb "#f4a0a0" lw 1 }
do for [k=1:9] { set arrow from 1.5*k, graph 0 to 1.5*k, graph 1 nohead lc rgb "#a0b8f4" lw 1 dt 2 }
plot '../../seed/grid-fine-u030-still.csv' using ($1*100):2 with lines lw 2 lc rgb "#303030" title "fine, 2.5 mm cells", \
     '../ladder/grid-seed-u030-still.csv' using ($1*100):2 with lines lw 2 lc rgb "#d62728" title "seed, 10 x 10 mm cells", \
     'grid-seed15-u030-still.csv' using ($1*100):2 with lines lw 2 lc rgb "#1f77b4" title "seed15, 10 x 15 mm cells"
