set terminal pngcairo size 920,420 noenhanced
set output "/work/main/results/paper/realtime/realtime.png"
set multiplot layout 1,2 title "Inference delay d: samplers under a delayed chunk (PushT, h = 4)"
set xlabel "inference delay d (control steps)"
set ylabel "score (max coverage)"
set key bottom right
set grid
set yrange [0:1]
set title "drift 0"
plot "/work/main/results/paper/realtime/realtime.dat" index 0 using 1:2:3:4 with yerrorlines title "random", "/work/main/results/paper/realtime/realtime.dat" index 1 using 1:2:3:4 with yerrorlines title "selfgad", "/work/main/results/paper/realtime/realtime.dat" index 2 using 1:2:3:4 with yerrorlines title "selfgad, delay-aware", "/work/main/results/paper/realtime/realtime.dat" index 3 using 1:2:3:4 with yerrorlines title "RTC", "/work/main/results/paper/realtime/realtime.dat" index 4 using 1:2:3:4 with yerrorlines title "coherence (N=16)", "/work/main/results/paper/realtime/realtime.dat" index 5 using 1:2:3:4 with yerrorlines title "BID (N=15)"
set title "drift 1"
plot "/work/main/results/paper/realtime/realtime.dat" index 6 using 1:2:3:4 with yerrorlines title "random", "/work/main/results/paper/realtime/realtime.dat" index 7 using 1:2:3:4 with yerrorlines title "selfgad", "/work/main/results/paper/realtime/realtime.dat" index 8 using 1:2:3:4 with yerrorlines title "selfgad, delay-aware", "/work/main/results/paper/realtime/realtime.dat" index 9 using 1:2:3:4 with yerrorlines title "RTC", "/work/main/results/paper/realtime/realtime.dat" index 10 using 1:2:3:4 with yerrorlines title "coherence (N=16)", "/work/main/results/paper/realtime/realtime.dat" index 11 using 1:2:3:4 with yerrorlines title "BID (N=15)"
unset multiplot
