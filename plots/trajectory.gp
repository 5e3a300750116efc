# Figures of one `vtolverify simulate` run, from its trajectory.csv.
# Usage: gnuplot -e "run='out/paper'" plots/trajectory.gp   -> out/paper/trajectory.png
# Columns are addressed by their header names (units in brackets), so the script survives
# added columns.
if (!exists("run")) run = "out/paper"
set datafile separator ","
set terminal pngcairo noenhanced size 1400,1000 font "DejaVu Sans,11"
set output run."/trajectory.png"
set key top left box opaque
set grid
set multiplot layout 3,2 title "vtolverify simulate: ".run
f = run."/trajectory.csv"

set title "Position"; set xlabel "t [s]"; set ylabel "[m]"
plot f using "t [s]":"x [m]" with lines lw 2 title "x", \
     f using "t [s]":"x_d [m]" with lines dt 2 title "x_d", \
     f using "t [s]":"y [m]" with lines lw 2 title "y", \
     f using "t [s]":"z [m]" with lines lw 2 title "z", \
     f using "t [s]":"z_d [m]" with lines dt 2 title "z_d"

set title "Tracking error"; set ylabel "[m]"
plot f using "t [s]":(column("x [m]")-column("x_d [m]")) with lines title "x - x_d", \
     f using "t [s]":(column("y [m]")-column("y_d [m]")) with lines title "y - y_d", \
     f using "t [s]":(column("z [m]")-column("z_d [m]")) with lines title "z - z_d"

set title "Attitude"; set ylabel "[rad]"
plot f using "t [s]":"phi [rad]" with lines lw 2 title "phi", \
     f using "t [s]":"phi_d [rad]" with lines dt 2 title "phi_d", \
     f using "t [s]":"theta [rad]" with lines lw 2 title "theta", \
     f using "t [s]":"theta_d [rad]" with lines dt 2 title "theta_d", \
     f using "t [s]":"psi [rad]" with lines title "psi"

set title "Sliding variables"; set ylabel "S_z [m/s], S_att [rad/s]"
plot f using "t [s]":"S_z [m/s]" with lines title "S_z", \
     f using "t [s]":"S_phi [rad/s]" with lines title "S_phi", \
     f using "t [s]":"S_theta [rad/s]" with lines title "S_theta", \
     f using "t [s]":"S_psi [rad/s]" with lines title "S_psi"

set title "Thrust (applied; limits dashed)"; set ylabel "u_t [N]"
plot f using "t [s]":"u_t [N]" with lines lw 2 title "u_t", \
     60 with lines dt 3 lc "black" notitle, -60 with lines dt 3 lc "black" notitle

set title "Torques (applied)"; set ylabel "[N m]"
plot f using "t [s]":"tau_phi [N*m]" with lines title "tau_phi", \
     f using "t [s]":"tau_theta [N*m]" with lines title "tau_theta", \
     f using "t [s]":"tau_psi [N*m]" with lines title "tau_psi"
unset multiplot
