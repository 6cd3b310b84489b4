set terminal pngcairo size 460,420 noenhanced
set output "results/paper/fig3/fig3.png"
set multiplot layout 1,1 title "Fig. 3: sample efficiency on PushT, N in {1, 4, 8, 12, 16}"
set xlabel "samples N"
set ylabel "score (max coverage)"
set key bottom right
set grid
set yrange [0:1]
plot "results/paper/fig3/fig3.dat" index 0 using 1:2:3:4 with yerrorlines title "selfgad", "results/paper/fig3/fig3.dat" index 1 using 1:2:3:4 with yerrorlines title "coherence", "results/paper/fig3/fig3.dat" index 2 using 1:2:3:4 with yerrorlines title "bid (original BID)", "results/paper/fig3/fig3.dat" index 3 using 1:2:3:4 with yerrorlines title "bid (the reference code's)"
unset multiplot
