set terminal pngcairo size 460,420 noenhanced
set output "results/paper/fig5/fig5.png"
set multiplot layout 1,1 title "Fig. 5: Square at low, medium and high dataset variance"
set xlabel "dataset variance"
set ylabel "success rate"
set key bottom right
set grid
set yrange [0:1]
set xtics ("low" 0, "medium" 1, "high" 2)
set xrange [-0.5:2.5]
plot "results/paper/fig5/fig5.dat" index 0 using 1:2:3:4 with yerrorlines title "random", "results/paper/fig5/fig5.dat" index 1 using 1:2:3:4 with yerrorlines title "selfgad"
unset multiplot
