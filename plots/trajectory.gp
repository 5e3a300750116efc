# Figures of one `vtolverify simulate` run, from its trajectory.csv.
# Usage: gnuplot -e "run='out/paper'" plots/trajectory.gp   -> out/paper/trajectory.png
# Columns are addressed by their header names (units in brackets), so the script survives
# added columns. The look is style.gp, loaded from this script's own directory.
if (!exists("run")) run = "out/paper"
here = ARG0
while (strlen(here) > 0 && here[strlen(here):strlen(here)] ne "/") { here = here[1:strlen(here) - 1] }
load here."style.gp"
set datafile separator ","
set terminal pngcairo noenhanced size 1200,1300 font style_font
set output run."/trajectory.png"
set key top left
set multiplot layout 3,2 title "vtolverify simulate: ".run margins char mp_left, char mp_right, char mp_bottom, \
    char mp_top spacing char mp_xgap, char mp_ygap
f = run."/trajectory.csv"

set title "Position"; set ylabel "[m]"
plot f using "t [s]":"x_d [m]" with lines ls 10 title "x_d", \
     f using "t [s]":"z_d [m]" with lines ls 10 notitle, \
     f using "t [s]":"x [m]" with lines ls 1 title "x", \
     f using "t [s]":"y [m]" with lines ls 2 title "y", \
     f using "t [s]":"z [m]" with lines ls 3 title "z"

set title "Tracking error"; set ylabel "[m]"
plot f using "t [s]":(column("x [m]")-column("x_d [m]")) with lines ls 1 title "x - x_d", \
     f using "t [s]":(column("y [m]")-column("y_d [m]")) with lines ls 2 title "y - y_d", \
     f using "t [s]":(column("z [m]")-column("z_d [m]")) with lines ls 3 title "z - z_d"

set title "Attitude"; set ylabel "[rad]"
plot f using "t [s]":"phi_d [rad]" with lines ls 10 title "phi_d, theta_d", \
     f using "t [s]":"theta_d [rad]" with lines ls 10 notitle, \
     f using "t [s]":"phi [rad]" with lines ls 1 title "phi", \
     f using "t [s]":"theta [rad]" with lines ls 2 title "theta", \
     f using "t [s]":"psi [rad]" with lines ls 3 title "psi"

set title "Sliding variables"; set ylabel "S_z [m/s], S_att [rad/s]"
plot f using "t [s]":"S_z [m/s]" with lines ls 1 title "S_z", \
     f using "t [s]":"S_phi [rad/s]" with lines ls 2 title "S_phi", \
     f using "t [s]":"S_theta [rad/s]" with lines ls 3 title "S_theta", \
     f using "t [s]":"S_psi [rad/s]" with lines ls 4 title "S_psi"

set xlabel "t [s]"  # the bottom row only
set title "Thrust (applied; limits dotted)"; set ylabel "u_t [N]"
plot f using "t [s]":"u_t [N]" with lines ls 1 title "u_t", \
     60 with lines ls 11 notitle, -60 with lines ls 11 notitle

set title "Torques (applied)"; set ylabel "[N m]"
plot f using "t [s]":"tau_phi [N*m]" with lines ls 1 title "tau_phi", \
     f using "t [s]":"tau_theta [N*m]" with lines ls 2 title "tau_theta", \
     f using "t [s]":"tau_psi [N*m]" with lines ls 3 title "tau_psi"
unset multiplot
