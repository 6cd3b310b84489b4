set terminal pngcairo size 1380,420 noenhanced
set output "results/paper/fig8/fig8.png"
set multiplot layout 1,3 title "Fig. 8: score against beta under drift {0, 1, 1.5}"
set xlabel "beta (the reference's G)"
set ylabel "score (max coverage)"
set key bottom right
set grid
set yrange [0:1]
set logscale x 2
set title "drift 0"
plot "results/paper/fig8/fig8.dat" index 0 using 1:2:3:4 with yerrorlines title "selfgad", "results/paper/fig8/fig8.dat" index 2 using 1:2:3:4 with yerrorlines title "selfgad, squared norm", 0.974717 with lines dashtype 2 title "random", 0.985453 with lines linewidth 2 dashtype 3 title "adaptive: motion (running median)", 0.981228 with lines linewidth 2 dashtype 3 title "adaptive: motion_mean"
set title "drift 1"
plot "results/paper/fig8/fig8.dat" index 5 using 1:2:3:4 with yerrorlines title "selfgad", "results/paper/fig8/fig8.dat" index 7 using 1:2:3:4 with yerrorlines title "selfgad, squared norm", 0.682398 with lines dashtype 2 title "random", 0.916572 with lines linewidth 2 dashtype 3 title "adaptive: motion (running median)", 0.905309 with lines linewidth 2 dashtype 3 title "adaptive: motion_mean"
set title "drift 1.5"
plot "results/paper/fig8/fig8.dat" index 10 using 1:2:3:4 with yerrorlines title "selfgad", "results/paper/fig8/fig8.dat" index 12 using 1:2:3:4 with yerrorlines title "selfgad, squared norm", 0.588092 with lines dashtype 2 title "random", 0.839181 with lines linewidth 2 dashtype 3 title "adaptive: motion (running median)", 0.817498 with lines linewidth 2 dashtype 3 title "adaptive: motion_mean"
unset multiplot
