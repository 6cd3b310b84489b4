set terminal pngcairo size 1380,420 noenhanced
set output "results/paper/fig4/fig4.png"
set multiplot layout 1,3 title "Fig. 4: dynamic PushT, drift x action horizon"
set xlabel "action horizon h"
set ylabel "score (max coverage)"
set key bottom right
set grid
set yrange [0:1]
set title "drift 0"
plot "results/paper/fig4/fig4.dat" index 0 using 1:2:3:4 with yerrorlines title "random", "results/paper/fig4/fig4.dat" index 1 using 1:2:3:4 with yerrorlines title "coherence (N=4)", "results/paper/fig4/fig4.dat" index 2 using 1:2:3:4 with yerrorlines title "selfgad"
set title "drift 1"
plot "results/paper/fig4/fig4.dat" index 3 using 1:2:3:4 with yerrorlines title "random", "results/paper/fig4/fig4.dat" index 4 using 1:2:3:4 with yerrorlines title "coherence (N=4)", "results/paper/fig4/fig4.dat" index 5 using 1:2:3:4 with yerrorlines title "selfgad"
set title "drift 1.5"
plot "results/paper/fig4/fig4.dat" index 6 using 1:2:3:4 with yerrorlines title "random", "results/paper/fig4/fig4.dat" index 7 using 1:2:3:4 with yerrorlines title "coherence (N=4)", "results/paper/fig4/fig4.dat" index 8 using 1:2:3:4 with yerrorlines title "selfgad"
unset multiplot
