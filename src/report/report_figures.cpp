// The figures of the verification report, from the same data as its tables (ReportData).
// Each builder returns a Figure: data blocks plus the gnuplot commands that draw them.
#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "vtolverify/analysis/admissibility.hpp"
#include "vtolverify/report/embedded.hpp"
#include "vtolverify/output/figures.hpp"
#include "vtolverify/report/report.hpp"

namespace vtol {

namespace {

constexpr const char* kGainSets[2] = {"paper84", "paper86"};
constexpr double kSampleTimes[4] = {0.001, 0.005, 0.01, 0.0125};
// Column numbers (1-based, gnuplot) of RunSeries rows.
enum Col { cT = 1, cX, cY, cZ, cXd, cYd, cZd, cPhi, cTheta, cPsi, cPhid, cThetad, cUt, cTauPhi, cTauTheta, cTauPsi,
           cSz, cSphi, cStheta, cSpsi };
constexpr int kSCol[4] = {cSz, cSphi, cStheta, cSpsi};
const char* const kSUnit[4] = {"S_z [m/s]", "S_phi [rad/s]", "S_theta [rad/s]", "S_psi [rad/s]"};

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string ts_label(double ts) { return "t_s = " + num(ts) + " s"; }

std::string gains_label(const std::string& g) { return g == "paper84" ? "gains (84)" : "gains (86)"; }

const RunSeries* series(const ReportData& d, const std::string& g, double ts, PlantKind p, ControllerType c,
                        Feedforward ff) {
  for (const RunSeries& s : d.series) {
    if (s.key.gains == g && s.key.ts == ts && s.key.plant == p && s.key.controller == c && s.key.feedforward == ff) return &s;
  }
  return nullptr;
}

DataBlock block(const std::string& comment, const std::vector<std::array<double, 21>>& rows) {
  DataBlock b{comment + "; columns: t [s], x, y, z, x_d, y_d, z_d [m], phi, theta, psi, phi_d, theta_d [rad], "
                        "u_t [N], tau_phi, tau_theta, tau_psi [N*m], S_z [m/s], S_phi, S_theta, S_psi [rad/s]",
              {}};
  for (const auto& r : rows) b.rows.emplace_back(r.begin(), r.begin() + 20);
  return b;
}

const char* kHeader = "set grid\nset key top left box opaque font ',10'\n";

// Figures 2-5 / 6-9 of the paper: four sample times overlaid, hybrid plant, DTQSMC as printed.
std::vector<Figure> paper_figures(const ReportData& d, const std::string& g) {
  std::vector<Figure> out;
  std::vector<DataBlock> blocks;
  for (double ts : kSampleTimes) {
    const RunSeries* s = series(d, g, ts, PlantKind::hybrid, ControllerType::dtqsmc, Feedforward::as_printed);
    blocks.push_back(block(gains_label(g) + ", " + ts_label(ts) + ", hybrid plant, DTQSMC, every " +
                               std::to_string(s ? s->stride : 1) + "th sample",
                           s ? s->thinned : std::vector<std::array<double, 21>>{}));
  }
  auto overlay = [&](int col, const std::string& what, bool desired_col, int dcol) {
    std::string p = "plot ";
    for (int i = 0; i < 4; ++i) {
      p += std::string(i ? ", \\\n     " : "") + "data index " + std::to_string(i) + " using 1:" + std::to_string(col) +
           " with lines lw 1.5 title '" + what + ", " + ts_label(kSampleTimes[i]) + "'";
    }
    if (desired_col) p += ", \\\n     data index 0 using 1:" + std::to_string(dcol) + " with lines dt 2 lw 2 lc 'black' title 'desired'";
    return p + "\n";
  };
  const std::string title = gains_label(g) + ", hybrid plant (CVODE + ZOH), DTQSMC, law as printed";
  {
    Figure f{"paper", "attitude_" + g, "Attitude with its desired values, four sample times (paper's Fig. " +
                                  std::string(g == "paper84" ? "2" : "6") + ")", 1400, 1100, "", blocks};
    f.body = std::string(kHeader) + "set multiplot layout 3,1 title 'Attitude: " + title + "'\nset xlabel 't [s]'\n" +
             "set ylabel 'phi [rad]'\n" + overlay(cPhi, "phi", true, cPhid) + "set ylabel 'theta [rad]'\n" +
             overlay(cTheta, "theta", true, cThetad) + "set ylabel 'psi [rad]'\n" + overlay(cPsi, "psi", false, 0);
    out.push_back(f);
  }
  {
    Figure f{"paper", "position_" + g, "Position with the desired mission, four sample times (paper's Fig. " +
                                  std::string(g == "paper84" ? "3" : "7") + ")", 1400, 1100, "", blocks};
    f.body = std::string(kHeader) + "set multiplot layout 3,1 title 'Position: " + title + "'\nset xlabel 't [s]'\n" +
             "set ylabel 'x [m]'\n" + overlay(cX, "x", true, cXd) + "set ylabel 'y [m]'\n" + overlay(cY, "y", true, cYd) +
             "set ylabel 'z [m]'\n" + overlay(cZ, "z", true, cZd);
    out.push_back(f);
  }
  {
    const Saturation sat = d.base.controller.saturation;
    auto limits = [&](double lo, double hi) {
      return ", \\\n     " + num(lo) + " with lines dt 3 lw 2 lc 'red' title 'saturation limits', " + num(hi) +
             " with lines dt 3 lw 2 lc 'red' notitle\n";
    };
    auto strip = [](std::string p) { return p.substr(0, p.size() - 1); };
    Figure f{"paper", "inputs_" + g, "Applied thrust and torques with the saturation limits, four sample times (paper's Fig. " +
                                std::string(g == "paper84" ? "4" : "8") + ")", 1400, 1300, "", blocks};
    f.body = std::string(kHeader) + "set multiplot layout 4,1 title 'Inputs: " + title + "'\nset xlabel 't [s]'\n" +
             "set ylabel 'u_t [N]'\nset yrange [" + num(sat.u_t_min - 5) + ":" + num(sat.u_t_max + 5) + "]\n" +
             strip(overlay(cUt, "u_t", false, 0)) + limits(sat.u_t_min, sat.u_t_max) + "set yrange [" +
             num(-sat.tau_max - 0.5) + ":" + num(sat.tau_max + 0.5) + "]\n" + "set ylabel 'tau_phi [N m]'\n" +
             strip(overlay(cTauPhi, "tau_phi", false, 0)) + limits(-sat.tau_max, sat.tau_max) + "set ylabel 'tau_theta [N m]'\n" +
             strip(overlay(cTauTheta, "tau_theta", false, 0)) + limits(-sat.tau_max, sat.tau_max) + "set ylabel 'tau_psi [N m]'\n" +
             strip(overlay(cTauPsi, "tau_psi", false, 0)) + limits(-sat.tau_max, sat.tau_max);
    out.push_back(f);
  }
  {
    Figure f{"paper", "path3d_" + g, "The 3-D flight path, four sample times (paper's Fig. " +
                                std::string(g == "paper84" ? "5" : "9") + ")", 1200, 1000, "", blocks};
    std::string p = "splot ";
    for (int i = 0; i < 4; ++i) {
      p += std::string(i ? ", \\\n      " : "") + "data index " + std::to_string(i) + " using 2:3:4 with lines lw 1.5 title '" +
           ts_label(kSampleTimes[i]) + "'";
    }
    p += ", \\\n      data index 0 using 5:6:7 with lines dt 2 lw 2 lc 'black' title 'desired'\n";
    f.body = std::string(kHeader) + "set title '3-D path: " + title + "'\nset xlabel 'x [m]'\nset ylabel 'y [m]'\n" +
             "set zlabel 'z [m]' rotate parallel\nset view 60,30\nset ticslevel 0\n" + p;
    out.push_back(f);
  }
  return out;
}

// The same flight on both plants, and their difference, at the largest sample time.
Figure hybrid_vs_euler(const ReportData& d, const std::string& g) {
  const double ts = kSampleTimes[3];
  const RunSeries* h = series(d, g, ts, PlantKind::hybrid, ControllerType::dtqsmc, Feedforward::as_printed);
  const RunSeries* e = series(d, g, ts, PlantKind::euler, ControllerType::dtqsmc, Feedforward::as_printed);
  Figure f{"mismatch", "hybrid_vs_euler_" + g, "The same flight on the true sampled-data plant and on the Euler model, and their difference (" +
                                       gains_label(g) + ", " + ts_label(ts) + ")", 1400, 1200, "", {}};
  f.blocks.push_back(block("hybrid plant", h ? h->thinned : std::vector<std::array<double, 21>>{}));
  f.blocks.push_back(block("Euler model", e ? e->thinned : std::vector<std::array<double, 21>>{}));
  DataBlock diff{"hybrid minus Euler; columns: t [s], x [m], z [m], phi [rad], theta [rad]", {}};
  if (h && e) {
    for (std::size_t i = 0; i < std::min(h->thinned.size(), e->thinned.size()); ++i) {
      const auto& a = h->thinned[i];
      const auto& b = e->thinned[i];
      diff.rows.push_back({a[0], a[cX - 1] - b[cX - 1], a[cZ - 1] - b[cZ - 1], a[cPhi - 1] - b[cPhi - 1], a[cTheta - 1] - b[cTheta - 1]});
    }
  }
  f.blocks.push_back(diff);
  f.body = std::string(kHeader) + "set multiplot layout 2,2 title 'Hybrid vs Euler: " + gains_label(g) + ", " + ts_label(ts) +
           ", DTQSMC, law as printed'\nset xlabel 't [s]'\n"
           "set ylabel 'x [m]'\nplot data index 0 using 1:2 w l lw 2 title 'x hybrid', data index 1 using 1:2 w l dt 2 lw 2 title 'x Euler'\n"
           "set ylabel 'theta [rad]'\nplot data index 0 using 1:9 w l lw 1.5 title 'theta hybrid', data index 1 using 1:9 w l dt 2 lw 1.5 title 'theta Euler'\n"
           "set ylabel 'difference [m]'\nplot data index 2 using 1:2 w l lw 1.5 title 'x hybrid - x Euler', data index 2 using 1:3 w l lw 1.5 title 'z hybrid - z Euler'\n"
           "set ylabel 'difference [rad]'\nplot data index 2 using 1:4 w l lw 1.5 title 'phi hybrid - phi Euler', data index 2 using 1:5 w l lw 1.5 title 'theta hybrid - theta Euler'\n";
  return f;
}

// Each sliding variable with its band shaded: tanh beside sgn, the whole flight and a window.
Figure sliding(const ReportData& d, const std::string& g, double ts) {
  std::string name = "sliding_" + g + "_ts" + num(ts * 1000) + "ms";
  Figure f{"qsm", name, "Sliding variables with the theoretical band shaded, tanh beside sgn, whole flight and a 0.25-s window (" +
                     gains_label(g) + ", " + ts_label(ts) + ", hybrid plant, law as printed)", 1800, 1600, "", {}};
  const RunSeries* a = series(d, g, ts, PlantKind::hybrid, ControllerType::dtqsmc, Feedforward::as_printed);
  const RunSeries* b = series(d, g, ts, PlantKind::hybrid, ControllerType::dtsmc, Feedforward::as_printed);
  f.blocks.push_back(block("DTQSMC (tanh), whole flight", a ? a->thinned : std::vector<std::array<double, 21>>{}));
  f.blocks.push_back(block("DTQSMC (tanh), window", a ? a->window : std::vector<std::array<double, 21>>{}));
  f.blocks.push_back(block("DTSMC (sgn), whole flight", b ? b->thinned : std::vector<std::array<double, 21>>{}));
  f.blocks.push_back(block("DTSMC (sgn), window", b ? b->window : std::vector<std::array<double, 21>>{}));
  std::string body = std::string(kHeader) + "set key font ',9'\nset multiplot layout 4,4 title 'Sliding variables and bands: " +
                     gains_label(g) + ", " + ts_label(ts) + ", hybrid plant'\nset xlabel 't [s]'\n";
  for (int c = 0; c < kChannelCount; ++c) {
    for (int k = 0; k < 4; ++k) {
      const RunSeries* s = k < 2 ? a : b;
      const double band = s && s->band[c] ? *s->band[c] : NAN;
      const std::string which = std::string(k < 2 ? "tanh" : "sgn") + (k % 2 ? ", window" : ", flight");
      body += "set ylabel '" + std::string(kSUnit[c]) + "'\nset title '" + kChannelNames[c] + " " + which + "' font ',10'\n";
      body += "plot data index " + std::to_string(k) + " using 1:(-" + num(band) + "):(" + num(band) +
              ") with filledcurves fc rgb '#c8d8f0' title 'band " + num(band) + "', data index " + std::to_string(k) +
              " using 1:" + std::to_string(kSCol[c]) + " with " + (k % 2 ? "linespoints pt 7 ps 0.4" : "lines") +
              " lw 1 lc rgb '#c03020' title '" + kChannelNames[c] + "'\n";
    }
  }
  f.body = body;
  return f;
}

// Chattering: the torques over a short window, tanh against sgn, both plants, four t_s.
Figure chattering(const ReportData& d, const std::string& g) {
  Figure f{"chattering", "chattering_" + g, "tau_phi over a 0.25-s window: tanh against sgn, hybrid and Euler, four sample times (" +
                                  gains_label(g) + ", law as printed)", 1600, 1500, "", {}};
  std::string body = std::string(kHeader) + "set key font ',9'\nset multiplot layout 4,2 title 'Chattering of tau_phi: " +
                     gains_label(g) + ", tanh (DTQSMC) vs sgn (DTSMC)'\nset xlabel 't [s]'\nset ylabel 'tau_phi [N m]'\n";
  int idx = 0;
  for (double ts : kSampleTimes) {
    for (PlantKind p : {PlantKind::hybrid, PlantKind::euler}) {
      const RunSeries* a = series(d, g, ts, p, ControllerType::dtqsmc, Feedforward::as_printed);
      const RunSeries* b = series(d, g, ts, p, ControllerType::dtsmc, Feedforward::as_printed);
      f.blocks.push_back(block(std::string("tanh, ") + to_string(p) + ", " + ts_label(ts), a ? a->window : std::vector<std::array<double, 21>>{}));
      f.blocks.push_back(block(std::string("sgn, ") + to_string(p) + ", " + ts_label(ts), b ? b->window : std::vector<std::array<double, 21>>{}));
      // sgn first, thin and light; tanh on top, thick, so both stay visible where they overlap.
      body += "set title '" + std::string(to_string(p)) + ", " + ts_label(ts) + "' font ',10'\nplot data index " +
              std::to_string(idx + 1) + " using 1:14 with steps lw 1 lc rgb '#e08020' title 'sgn (DTSMC)', data index " +
              std::to_string(idx) + " using 1:14 with steps lw 2.5 lc rgb '#3030b0' title 'tanh (DTQSMC)'\n";
      idx += 2;
    }
  }
  f.body = body;
  return f;
}

Figure one_step(const ReportData& d) {
  Figure f{"mismatch", "one_step_mismatch", "One-step defect of the Euler model against the step size, log-log, with the fitted slopes", 1200, 900, "", {}};
  DataBlock b{"columns: h [s], max |D| position [m], attitude [rad], velocity [m/s], rate [rad/s]", {}};
  const OneStepMismatch& L = *d.ladder;  // report_figures draws this figure only when it exists
  for (std::size_t i = 0; i < L.h.size(); ++i) {
    std::vector<double> row = {L.h[i]};
    for (int g = 0; g < 4; ++g) {
      double m = 0;
      for (int j = 3 * g; j < 3 * g + 3; ++j) m = std::max(m, L.max_abs[i][static_cast<std::size_t>(j)]);
      row.push_back(m);
    }
    b.rows.push_back(row);
  }
  f.blocks.push_back(b);
  std::string body = std::string(kHeader) + "set logscale xy\nset format y '10^{%L}'\nset format y '%.0e'\nset xlabel 'h [s]'\n"
                     "set ylabel 'max |D| (SI units of each group)'\nset title 'One step: true flow minus one Euler step (19)-(24), "
                     "states of the gains (84), t_s = 1 ms flight'\nplot ";
  const char* groups[4] = {"position", "attitude", "velocity", "rate"};
  for (int g = 0; g < 4; ++g) {
    body += std::string(g ? ", " : "") + "data using 1:" + std::to_string(g + 2) + " with linespoints lw 2 pt 7 title '" +
            groups[g] + ", slope " + num(std::round(L.group_order[g] * 100) / 100) + "'";
  }
  f.body = body + "\n";
  return f;
}

Figure fitness(const ReportData& d, const std::string& g) {
  Figure f{"tables", "fitness_vs_ts_" + g, "Fitness (85) against t_s: the suite's values on both plants with the paper's published points (" +
                                     gains_label(g) + ")", 1500, 1000, "", {}};
  const char* states[6] = {"phi", "theta", "x", "y", "z", "average"};
  // The published points come from verification/paper_tables.csv (paper_fitness), only as markers.
  std::string body = std::string(kHeader) + "set key bottom left box opaque font ',9'\nset offsets graph 0.05, graph 0.05, graph 0.05, graph 0.35\n" +
                     "set multiplot layout 2,3 title 'Fitness (85) vs t_s: " + gains_label(g) +
                     ", DTQSMC, law as printed (mission reconstructed, errata E17)'\nset xlabel 't_s [s]'\nset ylabel 'fitness [%]'\n";
  for (int s = 0; s < 6; ++s) {
    DataBlock b{std::string(states[s]) + "; columns: t_s [s], hybrid [%], Euler [%], paper [%]", {}};
    for (double ts : kSampleTimes) {
      constexpr double kNone = std::numeric_limits<double>::quiet_NaN();  // no value: gnuplot skips it
      auto value_of = [&](PlantKind plant) {
        for (const RunRecord& r : d.runs) {
          if (r.key.gains != g || r.key.ts != ts || r.key.plant != plant || r.key.controller != ControllerType::dtqsmc ||
              r.key.feedforward != Feedforward::as_printed) {
            continue;
          }
          if (s == 5) return r.metrics.fitness_average.value_or(kNone);
          for (int t = 0; t < kTrackedCount; ++t) {
            if (kTrackedNames[t] == std::string(states[s])) return r.metrics.fitness[t].value_or(kNone);
          }
        }
        return kNone;
      };
      b.rows.push_back({ts, value_of(PlantKind::hybrid), value_of(PlantKind::euler),
                        paper_fitness(g, ts, states[s]).value_or(kNone)});
    }
    f.blocks.push_back(b);
    body += "set title '" + std::string(states[s]) + "' font ',11'\nplot data index " + std::to_string(s) +
            " using 1:2 with linespoints lw 2 pt 7 title 'suite, hybrid', data index " + std::to_string(s) +
            " using 1:3 with linespoints lw 2 dt 2 pt 5 title 'suite, Euler', data index " + std::to_string(s) +
            " using 1:4 with points pt 9 ps 2 lc 'black' title 'paper (published)'\n";
  }
  f.body = body;
  return f;
}

// Spectral radii against t_s with the admissible region shaded, per channel.
Figure admissibility(const ReportData& d, const std::string& g) {
  Figure f{"admissibility", "admissibility_" + g, "Spectral radius of each sliding channel against t_s, Euler model and zero-order hold; "
                                 "the admissible region (radius < 1) shaded (" + gains_label(g) + ")", 1500, 1000, "", {}};
  std::string body = std::string(kHeader) + "set multiplot layout 2,2 title 'Sampled-data stability: " + gains_label(g) +
                     "'\nset xlabel 't_s [s]'\nset ylabel 'spectral radius'\nset yrange [0:2.5]\n";
  Scenario s = d.base;
  apply_gain_preset(s, g);
  const Gains& G = s.controller.gains;
  for (int c = 0; c < kChannelCount; ++c) {
    DataBlock b{std::string(kChannelNames[c]) + "; columns: t_s [s], Euler radius, ZOH radius", {}};
    for (int i = 1; i <= 100; ++i) {
      const double ts = 0.0002 * i;
      b.rows.push_back({ts, spectral_radius(euler_closed_loop(G.k1[c], G.k2[c], G.lambda[c], ts)),
                        spectral_radius(zoh_closed_loop(G.k1[c], G.k2[c], G.lambda[c], ts))});
    }
    f.blocks.push_back(b);
    std::string marks;
    for (double ts : kSampleTimes) marks += "set arrow from " + num(ts) + ",0 to " + num(ts) + ",2.5 nohead dt 3 lc 'gray'\n";
    body += marks + "set title '" + std::string(kChannelNames[c]) + "' font ',11'\nplot data index " + std::to_string(c) +
            " using 1:(0):(1) with filledcurves fc rgb '#d8f0d8' title 'admissible (< 1)', data index " + std::to_string(c) +
            " using 1:2 with lines lw 2 title 'Euler model', data index " + std::to_string(c) +
            " using 1:3 with lines lw 2 title 'zero-order hold'\nunset arrow\n";
  }
  f.body = body + "\n";
  return f;
}

// ZOH spectral radius of phi over (k1, k2) at 5 ms, the paper's gains marked. The radius-1
// boundaries of both models are found by bisection in k1 for each k2 (not by gnuplot's
// contouring), so they are exact to the plotted resolution.
Figure gain_map(const ReportData& d) {
  const double ts = 0.005;
  Scenario s = d.base;
  apply_gain_preset(s, "paper84");
  const double lam = s.controller.gains.lambda[kChPhi];
  Figure f{"admissibility", "gain_map_phi", "ZOH spectral radius of the phi channel over (k_phi1, k_phi2) at t_s = 5 ms, lambda_phi = " +
               num(lam) + ", with the radius-1 boundaries of both models and the paper's gains (84) marked", 1300, 950, "", {}};
  DataBlock grid{"columns: k_phi1, k_phi2 [rad/s^2], ZOH radius (clipped at 3); blank lines separate grid rows", {}};
  for (int j = 0; j <= 80; ++j) {
    for (int i = 0; i <= 80; ++i) {
      const double k1 = -1.2 + 2.4 * i / 80.0, k2 = 20.0 * j / 80.0;
      grid.rows.push_back({k1, k2, std::min(3.0, spectral_radius(zoh_closed_loop(k1, k2, lam, ts)))});
    }
    grid.rows.push_back({});
  }
  auto boundary = [&](bool zoh) {
    DataBlock b{std::string(zoh ? "ZOH" : "Euler") + " radius = 1; columns: k_phi1, k_phi2 (one point per crossing)", {}};
    auto rho = [&](double k1, double k2) {
      return spectral_radius(zoh ? zoh_closed_loop(k1, k2, lam, ts) : euler_closed_loop(k1, k2, lam, ts)) - 1.0;
    };
    for (int j = 0; j <= 200; ++j) {
      const double k2 = 20.0 * j / 200.0;
      for (int i = 0; i < 240; ++i) {
        double lo = -1.2 + 2.4 * i / 240.0, hi = -1.2 + 2.4 * (i + 1) / 240.0;
        if ((rho(lo, k2) < 0) == (rho(hi, k2) < 0)) continue;
        for (int it = 0; it < 50; ++it) {
          const double mid = 0.5 * (lo + hi);
          ((rho(mid, k2) < 0) == (rho(lo, k2) < 0) ? lo : hi) = mid;
        }
        b.rows.push_back({0.5 * (lo + hi), k2});
      }
    }
    return b;
  };
  DataBlock mark{"columns: k_phi1, k_phi2 of gains (84)", {{Gains::paper84().k1[kChPhi], Gains::paper84().k2[kChPhi]}}};
  f.blocks = {grid, boundary(true), boundary(false), mark};
  f.body = std::string("set xlabel 'k_phi1'\nset ylabel 'k_phi2 [rad/s^2]'\nset xrange [-1.2:1.2]\nset yrange [0:20]\n"
                       "set cbrange [0:3]\nset cblabel 'ZOH spectral radius'\nset palette defined (0 '#1a6b2c', 1 '#f4f4c0', 2 '#e07a30', 3 '#7a1010')\n"
                       "set key outside top center horizontal box opaque\n"
                       "set title 'phi channel, lambda_phi of (84), t_s = 5 ms: spectral radius under zero-order hold' offset 0,-1\n"
                       "plot data index 0 using 1:2:3 with image notitle, "
                       "data index 1 using 1:2 with points pt 7 ps 0.5 lc 'black' title 'ZOH radius = 1', "
                       "data index 2 using 1:2 with points pt 6 ps 0.5 lc 'blue' title 'Euler radius = 1', "
                       "data index 3 using 1:2 with points pt 9 ps 3 lc 'magenta' title 'gains (84)'\n");
  return f;
}

}  // namespace

std::vector<Figure> report_figures(const ReportData& d) {
  std::vector<Figure> out;
  for (const char* g : kGainSets) {
    for (Figure& f : paper_figures(d, g)) out.push_back(std::move(f));
    out.push_back(hybrid_vs_euler(d, g));
    for (double ts : kSampleTimes) out.push_back(sliding(d, g, ts));
    out.push_back(chattering(d, g));
    out.push_back(fitness(d, g));
    out.push_back(admissibility(d, g));
  }
  if (d.ladder) out.push_back(one_step(d));
  out.push_back(gain_map(d));
  return out;
}

}  // namespace vtol

namespace vtol {

// ---- vtolverify plot RUN_DIR: the figures of one simulate run, from its trajectory.csv ----

std::vector<Figure> run_figures(const std::filesystem::path& csv_path, std::string& error) {
  std::ifstream in(csv_path);
  if (!in) {
    error = "cannot read '" + csv_path.string() + "'";
    return {};
  }
  std::string header;
  std::getline(in, header);
  std::vector<std::string> names;
  {
    std::stringstream hs(header);
    std::string n;
    while (std::getline(hs, n, ',')) names.push_back(n);
  }
  const char* wanted[] = {"t [s]", "x [m]", "y [m]", "z [m]", "x_d [m]", "y_d [m]", "z_d [m]", "phi [rad]",
                          "theta [rad]", "psi [rad]", "phi_d [rad]", "theta_d [rad]", "u_t [N]", "tau_phi [N*m]",
                          "tau_theta [N*m]", "tau_psi [N*m]", "S_z [m/s]", "S_phi [rad/s]", "S_theta [rad/s]", "S_psi [rad/s]"};
  std::vector<int> idx;
  for (const char* w : wanted) {
    const auto it = std::find(names.begin(), names.end(), w);
    if (it == names.end()) {
      error = "'" + csv_path.string() + "' has no column '" + w + "' (is it a vtolverify trajectory.csv?)";
      return {};
    }
    idx.push_back(static_cast<int>(it - names.begin()));
  }
  std::vector<std::array<double, 21>> rows;
  std::string line;
  long lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    std::vector<double> v;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) {
      char* end = nullptr;
      v.push_back(std::strtod(cell.c_str(), &end));
      if (end == cell.c_str() || *end != '\0') {
        error = "'" + csv_path.string() + "' line " + std::to_string(lineno) + ": '" + cell + "' is not a number";
        return {};
      }
    }
    if (v.size() != names.size()) {
      error = "'" + csv_path.string() + "' line " + std::to_string(lineno) + " has " + std::to_string(v.size()) +
              " fields, the header " + std::to_string(names.size());
      return {};
    }
    std::array<double, 21> r{};
    for (std::size_t i = 0; i < idx.size(); ++i) r[i] = v[static_cast<std::size_t>(idx[i])];
    rows.push_back(r);
  }
  if (rows.empty()) {
    error = "'" + csv_path.string() + "' has no samples";
    return {};
  }
  std::vector<Figure> out;
  const DataBlock b = block("trajectory of " + csv_path.string(), rows);
  auto fig = [&](const std::string& name, const std::string& caption, int h, const std::string& body) {
    out.push_back(Figure{"run", name, caption, 1400, h, std::string(kHeader) + body, {b}});
  };
  fig("run_position", "Position and the desired mission", 1100,
      "set multiplot layout 3,1 title 'Position'\nset xlabel 't [s]'\n"
      "set ylabel 'x [m]'\nplot data using 1:2 w l lw 2 title 'x', data using 1:5 w l dt 2 lw 2 title 'x_d'\n"
      "set ylabel 'y [m]'\nplot data using 1:3 w l lw 2 title 'y', data using 1:6 w l dt 2 lw 2 title 'y_d'\n"
      "set ylabel 'z [m]'\nplot data using 1:4 w l lw 2 title 'z', data using 1:7 w l dt 2 lw 2 title 'z_d'\n");
  fig("run_attitude", "Attitude and its desired values", 1100,
      "set multiplot layout 3,1 title 'Attitude'\nset xlabel 't [s]'\n"
      "set ylabel 'phi [rad]'\nplot data using 1:8 w l lw 1.5 title 'phi', data using 1:11 w l dt 2 lw 2 title 'phi_d'\n"
      "set ylabel 'theta [rad]'\nplot data using 1:9 w l lw 1.5 title 'theta', data using 1:12 w l dt 2 lw 2 title 'theta_d'\n"
      "set ylabel 'psi [rad]'\nplot data using 1:10 w l lw 1.5 title 'psi'\n");
  fig("run_inputs", "Applied thrust and torques", 1200,
      "set multiplot layout 4,1 title 'Applied inputs'\nset xlabel 't [s]'\n"
      "set ylabel 'u_t [N]'\nplot data using 1:13 w l lw 1.5 title 'u_t'\n"
      "set ylabel 'tau_phi [N m]'\nplot data using 1:14 w l lw 1.5 title 'tau_phi'\n"
      "set ylabel 'tau_theta [N m]'\nplot data using 1:15 w l lw 1.5 title 'tau_theta'\n"
      "set ylabel 'tau_psi [N m]'\nplot data using 1:16 w l lw 1.5 title 'tau_psi'\n");
  fig("run_sliding", "Sliding variables", 1200,
      "set multiplot layout 4,1 title 'Sliding variables'\nset xlabel 't [s]'\n"
      "set ylabel 'S_z [m/s]'\nplot data using 1:17 w l title 'S_z'\nset ylabel 'S_phi [rad/s]'\nplot data using 1:18 w l title 'S_phi'\n"
      "set ylabel 'S_theta [rad/s]'\nplot data using 1:19 w l title 'S_theta'\nset ylabel 'S_psi [rad/s]'\nplot data using 1:20 w l title 'S_psi'\n");
  return out;
}

}  // namespace vtol
