set terminal pngcairo size 460,420 noenhanced
set output "results/paper/fig6/fig6.png"
set multiplot layout 1,1 title "Fig. 6 stand-in: flow-matching action head (GR00T-N1's formulation), with and without Self-GAD"
set xlabel "task"
set ylabel "score"
set key bottom right
set grid
set yrange [0:1]
set xtics ("lift_flow" 0, "pusht_flow" 1)
set xrange [-0.5:1.5]
plot "results/paper/fig6/fig6.dat" index 0 using 1:2:3:4 with yerrorlines title "random", "results/paper/fig6/fig6.dat" index 1 using 1:2:3:4 with yerrorlines title "selfgad", "results/paper/fig6/fig6.dat" index 2 using 1:2:3:4 with yerrorlines title "selfgad, prior start", "results/paper/fig6/fig6.dat" index 3 using 1:2:3:4 with yerrorlines title "selfgad, G = 62.5"
unset multiplot
