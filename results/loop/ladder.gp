# The amplitude ladder (issue 17): response per unit amplitude against height, and against A.
# usage: gnuplot -e "dir='.'" ladder.gp   (ladder.csv, ladder-profiles.csv from ladder.py)
if (!exists("dir")) dir = '.'
set terminal pngcairo size 1500,500 font ",11"
set output dir.'/ladder.png'
set datafile separator ","
set datafile missing "nan"
set grid
set multiplot layout 1,3 title "Amplitude ladder, U = 0.030 m/s, f = 2 Hz, seed grid; member mean, errors = member scatter s/{/Symbol \326}n"
set xlabel "height above the mean piston z [cm]"
set ylabel "|X|/A of the 2 Hz harmonic of {/Symbol f} [1/m]"
set logscale y
set xrange [0:12]
set key top right
amps = system("awk -F, '!/^#/ && $1 != \"amplitude\" {printf \"%g \", $1*1e3}' ".dir."/ladder.csv")
blocks = words(amps)
plot for [b=0:blocks-1] dir.'/ladder-profiles.csv' index b using ($2*100):4:5 with yerrorlines pt 7 ps 0.5 \
       lc b+1 title "A = ".word(amps, b+1)." mm", \
     for [b=0:blocks-1] dir.'/ladder-profiles.csv' index b using ($2*100):6 with lines dt 2 lc b+1 title (b == 0 ? "dashed: still-bed noise / A" : "")
unset logscale y
set xlabel "piston amplitude A [mm]"
set ylabel "|X|/A [1/m]"
set xrange [0:1.7]
set autoscale y
set key top right
plot dir.'/ladder.csv' using ($1*1e3):5:6 every ::1 with yerrorlines pt 7 title "z = 0.5 cm", \
     '' using ($1*1e3):8:9 every ::1 with yerrorlines pt 7 title "z = 1.1 cm", \
     '' using ($1*1e3):11:12 every ::1 with yerrorlines pt 7 title "z = 2.1 cm", \
     '' using ($1*1e3):14:15 every ::1 with yerrorlines pt 7 title "z = 3.1 cm"
set ylabel "above the near field: -Im k [1/m] (left), speed [mm/s] (right)"
set y2tics
set yrange [-25:10]
set y2range [0:200]
set key top left
plot dir.'/ladder.csv' using ($1*1e3):17:18 every ::1 with yerrorlines pt 7 title "-Im k", \
     '' using ($1*1e3):($19*1e3):($20*1e3) every ::1 axes x1y2 with yerrorlines pt 5 title "phase speed", \
     '' using ($1*1e3):($21*1e3):($22*1e3) every ::1 axes x1y2 with yerrorlines pt 9 title "band speed"
unset multiplot
