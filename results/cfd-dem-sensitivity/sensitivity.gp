# Relative change of each measured quantity against the default run, per varied parameter.
# usage: gnuplot -e "file='sensitivity.csv'; outfile='sensitivity.png'" sensitivity.gp
set datafile separator ","
set terminal pngcairo size 1100,600 font "DejaVu Sans,10"
set output outfile
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.8 border -1
set boxwidth 0.9
set yrange [-100:150]
set ylabel "change against the default run [%]"
set xtics rotate by -30
set key top left horizontal
set grid ytics
set title "CFD-DEM sensitivity, seed scene U = 0.030 m/s vibrated, 5 s (10 cycles) per run (seed2: a second realisation)"
plot file every ::1 using (100*$2):xtic(1) title "bed height", '' every ::1 using (100*$3) title "2 Hz amplitude at 2 cm", \
     '' every ::1 using (100*$4) title "2 Hz amplitude at 5 cm", '' every ::1 using (100*$6) title "phase speed"
