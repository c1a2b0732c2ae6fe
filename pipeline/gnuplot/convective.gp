# voidwave demo convective: the frames of convective.gif, the envelope of the impulse
# response of the linearised model (log10, pulse = 0) at the seed bed (a: convective) and
# with P' lowered past the absolute boundary (b: absolute). Data: convective-frames.dat
# (one index per frame: z - z_source, log10 envelope a, log10 envelope b).
# Set above this body by voidwave demo (convective.gp): x_low, x_high [m], floor_log,
# top_log, caption_a, caption_b, boundary (P' at the absolute boundary [Pa], a string), and
# per frame the arrays t [s], ma, mb (the envelopes' maxima), sa, sb (at the source).
set terminal gif animate delay 10 loop 0 size 960,720
set output 'convective.gif'
set xrange [x_low:x_high]
set yrange [floor_log:top_log]
set xlabel 'z - z_{source} [m]'
set ylabel "log_{10} envelope of phi' (pulse = 0)"
set grid ytics
set style fill transparent solid 0.35
set arrow 1 from 0,floor_log to 0,top_log nohead dt 2 lw 2 lc rgb 'black'
set label 1 'source' at 0,top_log - 0.3 offset 0.5,0
do for [f = 1:|t|] {
  set multiplot layout 2,1
  set title sprintf("(a) seed bed: %s\nt = %.1f s: max %.3g, at the source %.2g x pulse: " . \
                    "grows while it travels away", caption_a, t[f], ma[f], sa[f])
  plot 'convective-frames.dat' index f-1 using 1:2 with filledcurves y1=floor_log \
         lc rgb '#1f77b4' notitle, \
       '' index f-1 using 1:2 w l lw 2 lc rgb '#1f77b4' notitle
  set title sprintf("(b) P' lowered past the absolute boundary (%s Pa): %s\nt = %.1f s: " . \
                    "max %.3g, at the source %.2g x pulse: grows in place, spreads both ways", \
                    boundary, caption_b, t[f], mb[f], sb[f])
  plot 'convective-frames.dat' index f-1 using 1:3 with filledcurves y1=floor_log \
         lc rgb '#d62728' notitle, \
       '' index f-1 using 1:3 w l lw 2 lc rgb '#d62728' notitle
  unset multiplot
}
unset output
