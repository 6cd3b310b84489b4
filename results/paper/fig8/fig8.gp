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
plot "results/paper/fig8/fig8.dat" index 0 using 1:2:3:4 with yerrorlines title "selfgad", "results/paper/fig8/fig8.dat" index 2 using 1:2:3:4 with yerrorlines title "selfgad, squared norm", 0.974717 with lines dashtype 2 title "random"
set title "drift 1"
plot "results/paper/fig8/fig8.dat" index 3 using 1:2:3:4 with yerrorlines title "selfgad", "results/paper/fig8/fig8.dat" index 5 using 1:2:3:4 with yerrorlines title "selfgad, squared norm", 0.682398 with lines dashtype 2 title "random"
set title "drift 1.5"
plot "results/paper/fig8/fig8.dat" index 6 using 1:2:3:4 with yerrorlines title "selfgad", "results/paper/fig8/fig8.dat" index 8 using 1:2:3:4 with yerrorlines title "selfgad, squared norm", 0.588092 with lines dashtype 2 title "random"
unset multiplot
