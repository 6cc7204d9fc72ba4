# gnuplot script written by hm_sweep; run from its directory: gnuplot sweep-nvidia-vulkan.gp
set terminal pngcairo size 1100,700 noenhanced
set output 'sweep-nvidia-vulkan.png'
set title "hm_sweep: error vs GPU time per frame, demo scene 1920x1080, vulkan\nNVIDIA H200 / Vulkan 1.4.312 / NVIDIA 580.178.04"
set xlabel 'total GPU time per frame (ms, median)'
set ylabel 'display RMSE (ACES+sRGB, 0..1) vs the path-traced truth'
set arrow from graph 0, first 0.00211866 to graph 1, first 0.00211866 nohead dt 3 lc rgb 'gray'
set label 'truth noise' at graph 0.01, first 0.00211866 offset 0,0.6 tc rgb 'gray'
set arrow from graph 0, first 0.0287014 to graph 1, first 0.0287014 nohead dt 3 lc rgb 'blue'
set label 'reference preset 1x' at graph 0.01, first 0.0287014 offset 0,0.6 tc rgb 'blue'
set grid
set key outside right top
plot 'sweep-nvidia-vulkan.dat' index 0 using 1:2 with linespoints pt 7 ps 1.2 title 'shadow_resolution', 'sweep-nvidia-vulkan.dat' index 1 using 1:2 with linespoints pt 7 ps 1.2 title 'shadow_cascades', 'sweep-nvidia-vulkan.dat' index 2 using 1:2 with linespoints pt 7 ps 1.2 title 'pcf_radius', 'sweep-nvidia-vulkan.dat' index 3 using 1:2 with linespoints pt 7 ps 1.2 title 'ao_directions', 'sweep-nvidia-vulkan.dat' index 4 using 1:2 with linespoints pt 7 ps 1.2 title 'ao_steps', 'sweep-nvidia-vulkan.dat' index 5 using 1:2 with linespoints pt 7 ps 1.2 title 'contact_steps', 'sweep-nvidia-vulkan.dat' index 6 using 1:2 with linespoints pt 7 ps 1.2 title 'prefilter_samples', 'sweep-nvidia-vulkan.dat' index 7 using 1:2 with linespoints pt 7 ps 1.2 title 'prefilter_size', 'sweep-nvidia-vulkan.dat' index 8 using 1:2 with linespoints pt 7 ps 1.2 title 'lut_size', 'sweep-nvidia-vulkan.dat' index 9 using 1:2 with linespoints pt 7 ps 1.2 title 'lut_samples', 'sweep-nvidia-vulkan.dat' index 10 using 1:2 with linespoints pt 7 ps 1.2 title 'msaa', 'sweep-nvidia-vulkan.dat' index 11 using 1:2 with linespoints pt 7 ps 1.2 title 'fxaa', 'sweep-nvidia-vulkan.dat' index 12 using 1:2 with steps lw 2 lc rgb 'black' dt 2 title 'Pareto front', 'sweep-nvidia-vulkan.dat' index 12 using 1:2 with points pt 6 ps 2.2 lc rgb 'black' notitle, 'sweep-nvidia-vulkan.dat' index 13 using 1:2 with points pt 5 ps 1.8 lc rgb 'red' title 'presets', 'sweep-nvidia-vulkan.dat' index 13 using 1:2:3 with labels offset 0,1.2 tc rgb 'red' notitle
