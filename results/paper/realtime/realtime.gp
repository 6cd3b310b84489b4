set terminal pngcairo size 920,640 noenhanced
set output "results/paper/realtime/realtime.png"
set multiplot layout 1,2 title "Inference delay d: samplers under a delayed chunk (PushT, h = 4)"
set xlabel "inference delay d (control steps)"
set ylabel "score (max coverage)"
set key below maxrows 6 font ",9"
set grid
set yrange [0.5:1]
set title "drift 0"
plot "results/paper/realtime/realtime.dat" index 0 using 1:2:3:4 with yerrorlines title "random", "results/paper/realtime/realtime.dat" index 1 using 1:2:3:4 with yerrorlines title "selfgad", "results/paper/realtime/realtime.dat" index 2 using 1:2:3:4 with yerrorlines title "selfgad, delay-aware", "results/paper/realtime/realtime.dat" index 3 using 1:2:3:4 with yerrorlines title "RTC", "results/paper/realtime/realtime.dat" index 4 using 1:2:3:4 with yerrorlines title "coherence (N=16)", "results/paper/realtime/realtime.dat" index 5 using 1:2:3:4 with yerrorlines title "BID (N=15)"
set title "drift 1"
plot "results/paper/realtime/realtime.dat" index 12 using 1:2:3:4 with yerrorlines title "random", "results/paper/realtime/realtime.dat" index 13 using 1:2:3:4 with yerrorlines title "selfgad", "results/paper/realtime/realtime.dat" index 14 using 1:2:3:4 with yerrorlines title "selfgad, delay-aware", "results/paper/realtime/realtime.dat" index 15 using 1:2:3:4 with yerrorlines title "RTC", "results/paper/realtime/realtime.dat" index 16 using 1:2:3:4 with yerrorlines title "coherence (N=16)", "results/paper/realtime/realtime.dat" index 17 using 1:2:3:4 with yerrorlines title "BID (N=15)", "results/paper/realtime/realtime.dat" index 18 using 1:2:3:4 with yerrorlines title "random (real clock)", "results/paper/realtime/realtime.dat" index 19 using 1:2:3:4 with yerrorlines title "selfgad (real clock)", "results/paper/realtime/realtime.dat" index 20 using 1:2:3:4 with yerrorlines title "selfgad, delay-aware (real clock)", "results/paper/realtime/realtime.dat" index 21 using 1:2:3:4 with yerrorlines title "RTC (real clock)", "results/paper/realtime/realtime.dat" index 22 using 1:2:3:4 with yerrorlines title "coherence (N=16) (real clock)", "results/paper/realtime/realtime.dat" index 23 using 1:2:3:4 with yerrorlines title "BID (N=15) (real clock)"
unset multiplot
