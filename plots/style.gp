# The style of every vtolverify figure. Each figure script starts with `load 'style.gp'`;
# the program writes this file (plots/style.gp, compiled in) beside the scripts in
# figures/. Restyle by editing plots/style.gp before building, or figures/style.gp and
# re-render there with `gnuplot NAME.gp`. The program chooses the terminal (pngcairo for
# the PNG, svg) and its size in pixels; the terminal's font is style_font, sized for a
# figure shown 1200 px wide.

style_font = 'DejaVu Sans,13'
set encoding utf8

# Colours: the Okabe-Ito palette, distinguishable with the common colour-vision
# deficiencies. Line types 1-6 are the series of a plot, in this order; where a figure
# overlays the report's four sample times, t_s = 1, 5, 10, 12.5 ms are 1, 2, 3, 4.
set linetype 1 lc rgb '#0072B2' lw 2 dt solid pt 7 ps 1.3   # blue
set linetype 2 lc rgb '#E69F00' lw 2 dt solid pt 5 ps 1.3   # orange
set linetype 3 lc rgb '#009E73' lw 2 dt solid pt 9 ps 1.5   # bluish green
set linetype 4 lc rgb '#CC79A7' lw 2 dt solid pt 11 ps 1.5  # reddish purple
set linetype 5 lc rgb '#56B4E9' lw 2 dt solid pt 13 ps 1.5  # sky blue
set linetype 6 lc rgb '#D55E00' lw 2 dt solid pt 15 ps 1.3  # vermillion
set linetype 7 lc rgb '#000000' lw 2 dt solid pt 7 ps 1.3   # black
set linetype 8 lc rgb '#999999' lw 1 dt solid pt 7 ps 1.0   # grey
set linetype cycle 8

# Line styles (`ls N`): 1-6 the series, as the line types; 9 and up by role.
do for [i = 1:6] { set style line i lt i }
set style line 9 lc rgb '#A0A0A0' lw 1                      # the box of a key
set style line 10 lc rgb '#000000' lw 1.5 dt (8, 6)         # desired value, reference
set style line 11 lc rgb '#D55E00' lw 2 dt (3, 4)           # limit (saturation)
set style line 12 lc rgb '#CFE0F1'                          # shaded region: a band, the admissible set
set style line 13 lc rgb '#707070' lw 1.2 dt (4, 4)         # guide: a marked value or edge
set style line 14 lc rgb '#D55E00' lw 1                     # a measured signal over a shaded region
set style line 15 lc rgb '#D55E00' lw 1 pt 7 ps 0.6         # the same, every sample marked
set style line 16 lc rgb '#0072B2' lw 2.5                   # tanh law (DTQSMC), drawn on top
set style line 17 lc rgb '#E69F00' lw 1                     # sgn law (DTSMC), drawn first, beneath
set style line 18 lc rgb '#0072B2' lw 2 pt 7 ps 1.3        # hybrid plant (CVODE + ZOH)
set style line 19 lc rgb '#D55E00' lw 2 dt (8, 5) pt 5 ps 1.3  # Euler model
set style line 20 lc rgb '#000000' pt 9 ps 2.2              # published value, a marked point
set style line 21 lc rgb '#000000' pt 7 ps 0.45             # a boundary traced point by point
set style line 22 lc rgb '#0072B2' pt 6 ps 0.9              # a second boundary
set style line 23 lc rgb '#CC79A7' lw 2 pt 5 ps 2.4         # a marked design point
set style line 24 lc rgb '#E4E4E4' lw 1                     # the grid

# Shaded regions and rectangles solid and borderless; keys boxed, opaque, samples left of
# their text; a light grid behind the data; ticks outside, on the left and bottom only.
set style fill solid 1.0 noborder
set style rectangle fillstyle solid 1.0 noborder
set key box ls 9 opaque Left reverse samplen 2.5 spacing 1.15 width 1 font ',12'
set grid xtics ytics ls 24 back
set border lw 1 lc rgb '#404040'
set tics out scale 0.6 nomirror
set title font ',13'

# Heat maps: a sequential palette (viridis), and for a spectral radius on [0, 3] a
# diverging one, white at the stability limit 1 (a script says `eval palette_radius`).
set palette defined (0 '#440154', 0.25 '#3B528B', 0.5 '#21918C', 0.75 '#5EC962', 1 '#FDE725')
palette_radius = "set palette defined (0 '#0072B2', 1 '#F7F7F7', 2 '#E69F00', 3 '#A33A00')"

# A grid of panels (multiplot): its margins and the gaps between panels, in characters.
# A key the panels share is centred in a strip mp_legend high at the bottom of the page
# (a script says `eval key_strip` before the plot that draws it).
mp_left = 13
mp_right = 3
mp_bottom = 3.5
mp_top = 4.5
mp_xgap = 12
mp_ygap = 4.5
mp_legend = 2.5
key_strip = "set key at screen 0.5, character (0.5 * mp_legend) center center horizontal width 0"
