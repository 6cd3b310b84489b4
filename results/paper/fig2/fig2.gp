set terminal pngcairo size 460,420 noenhanced
set output "results/paper/fig2/fig2.png"
set multiplot layout 1,1 title "Fig. 2: one sample, h = 1, static: random vs selfgad"
set xlabel "task (blocks: BlockPush)"
set ylabel "score (PushT: max coverage)"
set key bottom right
set grid
set yrange [0:1]
set xtics ("pusht" 0, "lift" 1, "square" 2, "blocks" 3, "kitchen" 4)
set xrange [-0.5:4.5]
plot "results/paper/fig2/fig2.dat" index 0 using 1:2:3:4 with yerrorlines title "random", "results/paper/fig2/fig2.dat" index 1 using 1:2:3:4 with yerrorlines title "selfgad"
unset multiplot
