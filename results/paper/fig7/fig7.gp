set terminal pngcairo size 460,420 noenhanced
set output "results/paper/fig7/fig7.png"
set multiplot layout 1,1 title "Fig. 7: inference-time Gaussian action noise on PushT"
set xlabel "action noise sigma"
set ylabel "max reward (score)"
set key bottom right
set grid
set yrange [0:1]
plot "results/paper/fig7/fig7.dat" index 0 using 1:2:3:4 with yerrorlines title "random"
unset multiplot
