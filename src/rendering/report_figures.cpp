// The figures of the verification report, from the same data as its tables (ReportData).
// Each builder returns a Figure: data blocks plus the gnuplot commands that draw them. The
// look (fonts, colours, line styles `ls N`, keys, panel margins `mp_*`) is plots/style.gp;
// the whole flights and the 0.25-s windows of each gain set are one shared file each.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "vtolverify/io/files.hpp"
#include "vtolverify/judgement/embedded.hpp"
#include "vtolverify/output/figures.hpp"
#include "vtolverify/output/run_output.hpp"
#include "vtolverify/rendering/report.hpp"

namespace vtol {

namespace {

// Column numbers (1-based, gnuplot) of RunSeries rows.
enum Col { cT = 1, cX, cY, cZ, cXd, cYd, cZd, cPhi, cTheta, cPsi, cPhid, cThetad, cUt, cTauPhi, cTauTheta, cTauPsi,
           cSz, cSphi, cStheta, cSpsi };
constexpr int kSCol[4] = {cSz, cSphi, cStheta, cSpsi};
const char* const kSUnit[4] = {"S_z [m/s]", "S_phi [rad/s]", "S_theta [rad/s]", "S_psi [rad/s]"};
// Line styles of plots/style.gp by role; series 1-4 are the sample times in order.
enum Ls { lsDesired = 10, lsLimit, lsRegion, lsGuide, lsSignal, lsSignalPoints, lsTanh, lsSgn, lsHybrid, lsEuler,
          lsPublished, lsBoundary, lsBoundary2, lsDesignPoint };
// Samples per whole-flight curve at most: finer than a pixel at the page's width.
constexpr std::size_t kFlightPoints = 1000;

using Rows = std::vector<std::array<double, 21>>;
using Shared = std::shared_ptr<const DataFile>;

std::string gp_num(double v) {  // a number in a command (ranges, positions), not for reading
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// A number for a reader: three significant digits, 1.01e-3 style below 0.01 and from 1000.
std::string sig3(double v) {
  if (v == 0.0) return "0";
  char buf[32];
  const double a = std::fabs(v);
  if (a >= 0.01 && a < 1000.0) {
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
  }
  std::snprintf(buf, sizeof buf, "%.2e", v);  // d.dde[+-]xx
  std::string s = buf;
  const std::size_t e = s.find('e');
  std::string mant = s.substr(0, e), exp = s.substr(e + 1);
  const bool neg = exp[0] == '-';
  exp = exp.substr(1);
  while (exp.size() > 1 && exp[0] == '0') exp.erase(0, 1);
  return mant + "e" + (neg ? "-" : "") + exp;
}

std::string ts_ms(double ts) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", ts * 1000);
  return buf;
}
std::string ts_label(double ts) { return "t_s = " + ts_ms(ts) + " ms"; }

std::string gains_label(const std::string& g) { return g == "paper84" ? "gains (84)" : "gains (86)"; }

std::string q(const std::string& s) {  // a gnuplot single-quoted string
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string ls(int n) { return "ls " + std::to_string(n); }

// A grid of panels with the style's margins; `legend`: room at the bottom for the key the
// panels share, drawn by key_strip() after them.
std::string grid(int rows, int cols, const std::string& title, bool legend) {
  return "set multiplot layout " + std::to_string(rows) + "," + std::to_string(cols) + " title " + q(title) +
         " margins char mp_left, char mp_right, char (mp_bottom" + (legend ? " + mp_legend" : "") +
         "), char mp_top spacing char mp_xgap, char mp_ygap\nunset key\n";
}

// One key for all panels, centred at the bottom of the page: a last, empty plot over the
// whole page whose entries (`with ... title ...`, drawn from NaN) are the only thing shown.
std::string key_strip(const std::vector<std::string>& entries) {
  std::string s = "set lmargin at screen 0.02\nset rmargin at screen 0.98\nset bmargin at screen 0.02\n"
                  "set tmargin at screen 0.98\nunset border\nunset tics\nunset title\nunset xlabel\nunset ylabel\n"
                  "unset grid\nunset arrow\nunset logscale\nset xrange [0:1]\nset yrange [0:1]\n"
                  "eval key_strip\nplot ";
  for (std::size_t i = 0; i < entries.size(); ++i) s += std::string(i ? ", " : "") + "NaN with " + entries[i];
  return s + "\n";
}

const RunSeries* series(const ReportData& d, const std::string& g, double ts, PlantKind p, ControllerType c,
                        Feedforward ff) {
  for (const RunSeries& s : d.series) {
    if (s.key.gains == g && s.key.ts == ts && s.key.plant == p && s.key.controller == c && s.key.feedforward == ff) return &s;
  }
  return nullptr;
}

const char* const kColumns =
    "columns: t [s], x, y, z, x_d, y_d, z_d [m], phi, theta, psi, phi_d, theta_d [rad], u_t [N], tau_phi, tau_theta, "
    "tau_psi [N*m], S_z [m/s], S_phi, S_theta, S_psi [rad/s]";

DataBlock block(const std::string& comment, const Rows& rows) {
  DataBlock b{comment + "; " + kColumns, {}};
  for (const auto& r : rows) b.rows.emplace_back(r.begin(), r.begin() + 20);
  return b;
}

// Rows thinned for drawing to at most `points`: bins of consecutive rows, each written as
// two rows holding every column's earlier and later extreme in the bin (at the bin's first
// and last time). A curve through them covers what all the rows would at the page's
// resolution; plain decimation would alias a signal that alternates from sample to sample.
std::vector<std::vector<double>> envelope(const std::vector<std::vector<double>>& rows, std::size_t points,
                                          std::size_t& bin) {
  bin = rows.size() <= points ? 1 : (2 * rows.size() + points - 1) / points;
  if (bin == 1) return rows;
  std::vector<std::vector<double>> out;
  for (std::size_t k = 0; k < rows.size(); k += bin) {
    const std::size_t end = std::min(rows.size(), k + bin);
    std::vector<double> first = rows[k], last = rows[end - 1];
    for (std::size_t c = 1; c < first.size(); ++c) {
      std::size_t lo = k, hi = k;
      for (std::size_t j = k; j < end; ++j) {
        if (rows[j][c] < rows[lo][c]) lo = j;
        if (rows[j][c] > rows[hi][c]) hi = j;
      }
      first[c] = rows[std::min(lo, hi)][c];
      last[c] = rows[std::max(lo, hi)][c];
    }
    out.push_back(first);
    if (end - k > 1) out.push_back(last);
  }
  return out;
}

// The whole flight, thinned to at most kFlightPoints rows.
DataBlock flight_block(const std::string& what, const RunSeries* s) {
  if (!s) return block(what + ", not run", {});
  const DataBlock all = block(what, s->thinned);
  std::size_t bin = 1;
  DataBlock b{all.comment, envelope(all.rows, kFlightPoints, bin)};
  b.comment = what + ", bins of " + std::to_string(s->stride) + " samples as their earlier and later extremes" +
              (bin > 1 ? " in bins of " + std::to_string(bin) + ", each as the earlier and the later extreme of every column"
                       : std::string()) + "; " + kColumns;
  return b;
}

// Index in flights_G.dat: the hybrid plant under DTQSMC (tanh) at t_s i, under DTSMC (sgn) at
// 4 + i, and the Euler model under DTQSMC at the largest t_s.
int flight_index(int i, bool sgn) { return (sgn ? 4 : 0) + i; }
constexpr int kEulerFlight = 8;
// Index in windows_G.dat: t_s i, hybrid or Euler, tanh or sgn.
int window_index(int i, bool euler, bool sgn) { return 4 * i + (euler ? 2 : 0) + (sgn ? 1 : 0); }

Shared flights_file(const ReportData& d, const std::string& g) {
  auto f = std::make_shared<DataFile>();
  f->name = "flights_" + g + ".dat";
  f->var = "flights";
  f->comment = "whole flights, " + gains_label(g) + ", law as printed (index i: hybrid, DTQSMC, t_s i; 4 + i: hybrid, "
               "DTSMC; 8: Euler model, DTQSMC, t_s = 12.5 ms)";
  for (bool sgn : {false, true}) {
    for (double ts : kGridSampleTimes) {
      const ControllerType c = sgn ? ControllerType::dtsmc : ControllerType::dtqsmc;
      f->blocks.push_back(flight_block(gains_label(g) + ", " + ts_label(ts) + ", hybrid plant, " + (sgn ? "DTSMC (sgn)" : "DTQSMC (tanh)"),
                                       series(d, g, ts, PlantKind::hybrid, c, Feedforward::as_printed)));
    }
  }
  f->blocks.push_back(flight_block(gains_label(g) + ", " + ts_label(kGridSampleTimes[3]) + ", Euler model, DTQSMC (tanh)",
                                   series(d, g, kGridSampleTimes[3], PlantKind::euler, ControllerType::dtqsmc, Feedforward::as_printed)));
  return f;
}

Shared windows_file(const ReportData& d, const std::string& g) {
  auto f = std::make_shared<DataFile>();
  f->name = "windows_" + g + ".dat";
  f->var = "windows";
  f->comment = "every sample in t = 20 to 20.25 s, " + gains_label(g) + ", law as printed (index 4 i + k: t_s i; k = 0 "
               "hybrid DTQSMC, 1 hybrid DTSMC, 2 Euler DTQSMC, 3 Euler DTSMC)";
  for (double ts : kGridSampleTimes) {
    for (PlantKind p : {PlantKind::hybrid, PlantKind::euler}) {
      for (ControllerType c : {ControllerType::dtqsmc, ControllerType::dtsmc}) {
        const RunSeries* s = series(d, g, ts, p, c, Feedforward::as_printed);
        f->blocks.push_back(block(gains_label(g) + ", " + ts_label(ts) + ", " + (p == PlantKind::hybrid ? "hybrid plant" : "Euler model") +
                                      ", " + (c == ControllerType::dtsmc ? "DTSMC (sgn)" : "DTQSMC (tanh)") + ", every sample",
                                  s ? s->window : Rows{}));
      }
    }
  }
  return f;
}

std::string fig_no(const std::string& g, int first) { return std::to_string(g == "paper84" ? first : first + 4); }

// Figures 2-5 / 6-9 of the paper: four sample times overlaid, hybrid plant, DTQSMC as printed.
// The largest t_s is drawn first and 1 ms last, on top, the desired value over them (dashed).
std::vector<Figure> paper_figures(const ReportData& d, const std::string& g, const Shared& flights) {
  std::vector<Figure> out;
  auto overlay = [&](int col, int desired_col, const std::string& extra = "") {
    std::string p = "plot ";
    for (int i = 3; i >= 0; --i) {
      p += std::string(i < 3 ? ", " : "") + "flights index " + std::to_string(flight_index(i, false)) + " using 1:" +
           std::to_string(col) + " with lines " + ls(1 + i) + " notitle";
    }
    if (desired_col) p += ", flights index 0 using 1:" + std::to_string(desired_col) + " with lines " + ls(lsDesired) + " notitle";
    return p + extra + "\n";
  };
  auto key = [&](bool desired, bool limits) {
    std::vector<std::string> e;
    for (int i = 0; i < 4; ++i) e.push_back("lines " + ls(1 + i) + " title " + q(ts_label(kGridSampleTimes[i])));
    if (desired) e.push_back("lines " + ls(lsDesired) + " title 'desired'");
    if (limits) e.push_back("lines " + ls(lsLimit) + " title 'saturation limits'");
    return key_strip(e);
  };
  const std::string title = gains_label(g) + ", hybrid plant (CVODE + ZOH), DTQSMC, law as printed";
  {
    Figure f{"paper", "attitude_" + g, "Attitude phi, theta, psi with the desired values, four sample times (paper's Fig. " +
                                           fig_no(g, 2) + ")", 1200, 1050, "", {}, {flights}};
    f.body = grid(3, 1, "Attitude: " + title, true) + "set ylabel 'phi [rad]'\n" + overlay(cPhi, cPhid) +
             "set ylabel 'theta [rad]'\n" + overlay(cTheta, cThetad) + "set ylabel 'psi [rad]'\nset xlabel 't [s]'\n" +
             overlay(cPsi, 0) + key(true, false);
    out.push_back(f);
  }
  {
    Figure f{"paper", "position_" + g, "Position x, y, z with the desired mission, four sample times (paper's Fig. " +
                                           fig_no(g, 3) + ")", 1200, 1050, "", {}, {flights}};
    f.body = grid(3, 1, "Position: " + title, true) + "set ylabel 'x [m]'\n" + overlay(cX, cXd) + "set ylabel 'y [m]'\n" +
             overlay(cY, cYd) + "set ylabel 'z [m]'\nset xlabel 't [s]'\n" + overlay(cZ, cZd) + key(true, false);
    out.push_back(f);
  }
  {
    const Saturation sat = d.base.controller.saturation;
    auto limits = [&](double lo, double hi) {
      return ", " + gp_num(lo) + " with lines " + ls(lsLimit) + " notitle, " + gp_num(hi) + " with lines " + ls(lsLimit) + " notitle";
    };
    Figure f{"paper", "inputs_" + g, "Applied thrust u_t and torques tau_phi, tau_theta, tau_psi with the saturation limits, "
                                     "four sample times (paper's Fig. " + fig_no(g, 4) + ")", 1200, 1300, "", {}, {flights}};
    const std::string tau_range = "set yrange [" + gp_num(-sat.tau_max - 0.5) + ":" + gp_num(sat.tau_max + 0.5) + "]\n";
    f.body = grid(4, 1, "Inputs: " + title, true) + "set ylabel 'u_t [N]'\nset yrange [" +
             gp_num(sat.u_t_min - 5) + ":" + gp_num(sat.u_t_max + 5) + "]\n" + overlay(cUt, 0, limits(sat.u_t_min, sat.u_t_max)) +
             tau_range + "set ylabel 'tau_phi [N m]'\n" + overlay(cTauPhi, 0, limits(-sat.tau_max, sat.tau_max)) +
             "set ylabel 'tau_theta [N m]'\n" + overlay(cTauTheta, 0, limits(-sat.tau_max, sat.tau_max)) +
             "set ylabel 'tau_psi [N m]'\nset xlabel 't [s]'\n" + overlay(cTauPsi, 0, limits(-sat.tau_max, sat.tau_max)) +
             key(false, true);
    out.push_back(f);
  }
  {
    Figure f{"paper", "path3d_" + g, "The 3-D flight path with the desired one, four sample times (paper's Fig. " +
                                         fig_no(g, 5) + ")", 1200, 900, "", {}, {flights}};
    std::string p = "splot ";
    for (int i = 0; i < 4; ++i) p += "NaN with lines " + ls(1 + i) + " title " + q(ts_label(kGridSampleTimes[i])) + ", ";
    p += "NaN with lines " + ls(lsDesired) + " title 'desired'";
    for (int i = 3; i >= 0; --i) {
      p += ", flights index " + std::to_string(flight_index(i, false)) + " using 2:3:4 with lines " + ls(1 + i) + " notitle";
    }
    p += ", flights index 0 using 5:6:7 with lines " + ls(lsDesired) + " notitle";
    f.body = "set title " + q("3-D path: " + title) + "\nset key top left\nset xlabel 'x [m]'\nset ylabel 'y [m]'\n" +
             "set zlabel 'z [m]' rotate parallel\nset view 62,32\nset xyplane 0\n" + p + "\n";
    out.push_back(f);
  }
  return out;
}

// The same flight on both plants, and their difference, at the largest sample time.
Figure hybrid_vs_euler(const ReportData& d, const std::string& g, const Shared& flights) {
  const double ts = kGridSampleTimes[3];
  const RunSeries* h = series(d, g, ts, PlantKind::hybrid, ControllerType::dtqsmc, Feedforward::as_printed);
  const RunSeries* e = series(d, g, ts, PlantKind::euler, ControllerType::dtqsmc, Feedforward::as_printed);
  Figure f{"mismatch", "hybrid_vs_euler_" + g, "The same flight on the true sampled-data plant and on the Euler model (x, theta), "
                                               "and their difference (x, z, phi, theta) (" + gains_label(g) + ", " + ts_label(ts) +
                                               ")", 1200, 950, "", {}, {flights}};
  DataBlock diff{"hybrid minus Euler, thinned as flights_" + g + ".dat index " + std::to_string(flight_index(3, false)) +
                     "; columns: t [s], x [m], z [m], phi [rad], theta [rad]", {}};
  if (h && e) {
    std::vector<std::vector<double>> rows;
    for (std::size_t i = 0; i < std::min(h->thinned.size(), e->thinned.size()); ++i) {
      const auto& a = h->thinned[i];
      const auto& b = e->thinned[i];
      rows.push_back({a[0], a[cX - 1] - b[cX - 1], a[cZ - 1] - b[cZ - 1], a[cPhi - 1] - b[cPhi - 1], a[cTheta - 1] - b[cTheta - 1]});
    }
    std::size_t bin = 1;
    diff.rows = envelope(rows, kFlightPoints, bin);
  }
  f.blocks.push_back(diff);
  const std::string H = "flights index " + std::to_string(flight_index(3, false)), E = "flights index " + std::to_string(kEulerFlight);
  f.body = grid(2, 2, "Hybrid plant vs Euler model: " + gains_label(g) + ", " + ts_label(ts) + ", DTQSMC, law as printed", false) +
           "set key top left\n"
           "set title 'x'\nset ylabel 'x [m]'\nplot " + H + " using 1:2 with lines " + ls(lsHybrid) + " title 'hybrid plant', " +
           E + " using 1:2 with lines " + ls(lsEuler) + " title 'Euler model'\n"
           "set title 'theta'\nset ylabel 'theta [rad]'\nplot " + H + " using 1:9 with lines " + ls(lsHybrid) +
           " title 'hybrid plant', " + E + " using 1:9 with lines " + ls(lsEuler) + " title 'Euler model'\n"
           "set xlabel 't [s]'\nset title 'Position: hybrid minus Euler'\nset ylabel 'difference [m]'\nplot data using 1:2 with lines " + ls(1) +
           " title 'x', data using 1:3 with lines " + ls(2) + " title 'z'\n"
           "set title 'Attitude: hybrid minus Euler'\nset ylabel 'difference [rad]'\nplot data using 1:4 with lines " + ls(1) +
           " title 'phi', data using 1:5 with lines " + ls(2) + " title 'theta'\n";
  return f;
}

// Each sliding variable with its band shaded, tanh (left) beside sgn (right): the whole
// flight, or the 0.25-s window with every sample marked.
Figure sliding(const ReportData& d, const std::string& g, int i, const Shared& src, bool window) {
  const double ts = kGridSampleTimes[i];
  const std::string name = "sliding_" + g + "_ts" + gp_num(ts * 1000) + "ms" + (window ? "_window" : "");
  const std::string span = window ? "over the 0.25-s window t = 20 to 20.25 s, every sample marked" : "over the whole flight";
  Figure f{"qsm", name, "Sliding variables S_z, S_phi, S_theta, S_psi " + span + ", with the theoretical band shaded "
                        "(edges dashed); DTQSMC (tanh) left, DTSMC (sgn) right (" + gains_label(g) + ", " + ts_label(ts) +
                        ", hybrid plant, law as printed)", 1200, 1350, "", {}, {src}};
  f.embed = !window && i == 0;  // the other t_s and the windows are details, on demand
  const RunSeries* a = series(d, g, ts, PlantKind::hybrid, ControllerType::dtqsmc, Feedforward::as_printed);
  const RunSeries* b = series(d, g, ts, PlantKind::hybrid, ControllerType::dtsmc, Feedforward::as_printed);
  std::string body = grid(4, 2, "Sliding variables and bands " + std::string(window ? "(0.25 s from t = 20 s)" : "(whole flight)") +
                                    ": " + gains_label(g) + ", " + ts_label(ts) + ", hybrid plant", false);
  for (int c = 0; c < kChannelCount; ++c) {
    for (bool sgn : {false, true}) {
      const RunSeries* s = sgn ? b : a;
      const double band = s && s->band[c] ? *s->band[c] : NAN;  // NaN: no band
      const std::string idx = std::string(window ? "windows" : "flights") + " index " +
                              std::to_string(window ? window_index(i, false, sgn) : flight_index(i, sgn));
      body += "set title " + q(std::string(kChannelNames[c]) + ", " + (sgn ? "DTSMC (sgn)" : "DTQSMC (tanh)") + ": " +
                               (std::isfinite(band) ? "band " + sig3(band) : std::string("no band"))) + "\n";
      body += std::string(sgn ? "unset ylabel\n" : "set ylabel " + q(kSUnit[c]) + "\n");
      body += c == kChannelCount - 1 ? "set xlabel 't [s]'\n" : "unset xlabel\n";
      // The band shaded as one rectangle (not a polygon through every sample), the y range
      // at least 15 % beyond it.
      if (std::isfinite(band)) {
        body += "set object 1 rect from graph 0, first -" + gp_num(band) + " to graph 1, first " + gp_num(band) + " fc " +
                ls(lsRegion) + " behind\nset yrange [*<-" + gp_num(1.15 * band) + ":" + gp_num(1.15 * band) + "<*]\n";
      }
      body += "plot " + idx + " using 1:" + std::to_string(kSCol[c]) + " with " +
              (window ? "linespoints " + ls(lsSignalPoints) : "lines " + ls(lsSignal)) + " notitle";
      // Its edges again on top, visible where the signal covers the shading.
      if (std::isfinite(band)) {
        body += ", " + gp_num(-band) + " with lines " + ls(lsGuide) + " notitle, " + gp_num(band) + " with lines " + ls(lsGuide) +
                " notitle";
      }
      body += "\nunset object 1\nset autoscale y\n";
    }
  }
  f.body = body;
  return f;
}

// Chattering: tau_phi over the 0.25-s window, tanh against sgn, both plants, four t_s.
Figure chattering(const std::string& g, const Shared& windows) {
  Figure f{"chattering", "chattering_" + g, "tau_phi over the 0.25-s window t = 20 to 20.25 s: tanh (DTQSMC) against sgn "
                                            "(DTSMC), hybrid plant left, Euler model right, four sample times (" +
                                            gains_label(g) + ", law as printed)", 1200, 1300, "", {}, {windows}};
  std::string body = grid(4, 2, "Chattering of tau_phi: " + gains_label(g) + ", tanh (DTQSMC) vs sgn (DTSMC)", true);
  for (int i = 0; i < 4; ++i) {
    for (bool euler : {false, true}) {
      // sgn first, thin; tanh on top, thick, so both stay visible where they overlap.
      body += "set title " + q(std::string(euler ? "Euler model" : "hybrid plant") + ", " + ts_label(kGridSampleTimes[i])) + "\n";
      body += euler ? "unset ylabel\n" : "set ylabel 'tau_phi [N m]'\n";
      body += i == 3 ? "set xlabel 't [s]'\n" : "unset xlabel\n";
      body += "plot windows index " + std::to_string(window_index(i, euler, true)) + " using 1:" + std::to_string(cTauPhi) +
              " with steps " + ls(lsSgn) + " notitle, windows index " + std::to_string(window_index(i, euler, false)) +
              " using 1:" + std::to_string(cTauPhi) + " with steps " + ls(lsTanh) + " notitle\n";
    }
  }
  f.body = body + key_strip({"lines " + ls(lsTanh) + " title 'tanh (DTQSMC)'", "lines " + ls(lsSgn) + " title 'sgn (DTSMC)'"});
  return f;
}

Figure one_step(const ReportData& d) {
  Figure f{"mismatch", "one_step_mismatch", "One-step defect of the Euler model against the step size, log-log, with the fitted slopes", 1200, 850, "", {}};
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
  std::string body = "set logscale xy\nset format x '%g'\nset format y '%.0e'\nset xlabel 'h [s]'\n"
                     "set ylabel 'max |D| [m, rad, m/s, rad/s]'\nset key top left\nset title 'One step: true flow minus one Euler "
                     "step (19)-(24), states of the gains (84), t_s = 1 ms flight'\nplot ";
  const char* groups[4] = {"position [m]", "attitude [rad]", "velocity [m/s]", "rate [rad/s]"};
  for (int g = 0; g < 4; ++g) {
    char slope[16];
    std::snprintf(slope, sizeof slope, "%.2f", L.group_order[g]);
    // Dashes differ too: two groups can lie on one line (attitude and rate do).
    body += std::string(g ? ", " : "") + "data using 1:" + std::to_string(g + 2) + " with linespoints " + ls(1 + g) +
            " dt " + std::to_string(1 + g) + " title " + q(std::string(groups[g]) + ", slope " + slope);
  }
  f.body = body + "\n";
  return f;
}

Figure fitness(const ReportData& d, const std::string& g) {
  Figure f{"tables", "fitness_vs_ts_" + g, "Fitness (85) of phi, theta, x, y, z and their average against t_s: the suite's "
                                           "values on both plants with the paper's published points (" + gains_label(g) + ")",
           1200, 1150, "", {}};
  const char* states[6] = {"phi", "theta", "x", "y", "z", "average"};
  // The published points come from verification/paper_tables.csv (paper_fitness), only as markers.
  std::string body = grid(3, 2, "Fitness (85) vs t_s: " + gains_label(g) + ", DTQSMC, law as printed (mission reconstructed, "
                                "errata E17)", true) +
                     "set offsets graph 0.05, graph 0.05, graph 0.1, graph 0.1\nset xrange [0:0.014]\n";
  for (int s = 0; s < 6; ++s) {
    DataBlock b{std::string(states[s]) + "; columns: t_s [s], hybrid [%], Euler [%], paper [%]", {}};
    for (double ts : kGridSampleTimes) {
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
    body += "set title " + q(states[s]) + "\n";
    body += s % 2 ? "unset ylabel\n" : "set ylabel 'fitness [%]'\n";
    body += s >= 4 ? "set xlabel 't_s [s]'\n" : "unset xlabel\n";
    body += "plot data index " + std::to_string(s) + " using 1:2 with linespoints " + ls(lsHybrid) + " notitle, "
            "data index " + std::to_string(s) + " using 1:3 with linespoints " + ls(lsEuler) + " notitle, "
            "data index " + std::to_string(s) + " using 1:4 with points " + ls(lsPublished) + " notitle\n";
  }
  f.body = body + key_strip({"linespoints " + ls(lsHybrid) + " title 'suite, hybrid plant'",
                             "linespoints " + ls(lsEuler) + " title 'suite, Euler model'",
                             "points " + ls(lsPublished) + " title 'paper (published)'"});
  return f;
}

// Spectral radii against t_s with the admissible region shaded, per channel.
Figure admissibility(const ReportData& d, const std::string& g) {
  Figure f{"admissibility", "admissibility_" + g, "Spectral radius of each sliding channel (z, phi, theta, psi) against t_s, "
                                                  "Euler model and zero-order hold; the admissible region (radius < 1) shaded, "
                                                  "the report's sample times marked (" + gains_label(g) + ")", 1200, 900, "", {}};
  std::string body = grid(2, 2, "Sampled-data stability of the sliding loops: " + gains_label(g), true) +
                     "set yrange [0:2.5]\nset xtics 0.004\n";
  for (double ts : kGridSampleTimes) body += "set arrow from " + gp_num(ts) + ", graph 0 to " + gp_num(ts) + ", graph 1 nohead " + ls(lsGuide) + "\n";
  const std::size_t gi = g == kGridGainSets[0] ? 0 : 1;
  for (int c = 0; c < kChannelCount; ++c) {
    DataBlock b{std::string(kChannelNames[c]) + "; columns: t_s [s], Euler radius, ZOH radius", {}};
    const RadiusSweep& r = d.radii.sweeps[gi][static_cast<std::size_t>(c)];
    for (std::size_t i = 0; i < r.ts.size(); ++i) b.rows.push_back({r.ts[i], r.euler[i], r.zoh[i]});
    f.blocks.push_back(b);
    body += "set title " + q(kChannelNames[c]) + "\n";
    body += c % 2 ? "unset ylabel\n" : "set ylabel 'spectral radius'\n";
    body += c >= 2 ? "set xlabel 't_s [s]'\n" : "unset xlabel\n";
    body += "plot data index " + std::to_string(c) + " using 1:(0):(1) with filledcurves " + ls(lsRegion) +
            " notitle, data index " + std::to_string(c) + " using 1:2 with lines " + ls(lsEuler) + " notitle, data index " +
            std::to_string(c) + " using 1:3 with lines " + ls(lsHybrid) + " notitle\n";
  }
  f.body = body + key_strip({"filledcurves " + ls(lsRegion) + " title 'admissible (radius < 1)'",
                             "lines " + ls(lsEuler) + " title 'Euler model'",
                             "lines " + ls(lsHybrid) + " title 'zero-order hold (the true sampled-data loop)'",
                             "lines " + ls(lsGuide) + " title 'the sample times of the report'"});
  return f;
}

// ZOH spectral radius of phi over (k1, k2) at 5 ms, the paper's gains marked, with the
// radius-1 boundaries of both models (grid.hpp: RadiusFigures; found by bisection, not by
// gnuplot's contouring, so they are exact to the plotted resolution).
Figure gain_map(const ReportData& d) {
  const RadiusFigures& r = d.radii;
  Figure f{"admissibility", "gain_map_phi", "ZOH spectral radius of the phi channel over (k_phi1, k_phi2) at t_s = 5 ms, lambda_phi = " +
               sig3(r.map_lambda) + " 1/s, with the radius-1 boundaries of both models and the paper's gains (84) marked", 1200, 900, "", {}};
  DataBlock grid_block{"columns: k_phi1, k_phi2 [rad/s^2], ZOH radius (clipped at 3); blank lines separate grid rows", {}};
  const std::size_t row = static_cast<std::size_t>(r.map.area.k1_steps) + 1;
  for (std::size_t i = 0; i < r.map.points.size(); ++i) {
    const auto& [k1, k2, rho] = r.map.points[i];
    grid_block.rows.push_back({k1, k2, std::min(3.0, rho)});
    if ((i + 1) % row == 0) grid_block.rows.push_back({});
  }
  auto boundary = [&](bool zoh) {
    DataBlock b{std::string(zoh ? "ZOH" : "Euler") + " radius = 1; columns: k_phi1, k_phi2 (one point per crossing)", {}};
    for (const auto& [k1, k2] : zoh ? r.zoh_boundary : r.euler_boundary) b.rows.push_back({k1, k2});
    return b;
  };
  DataBlock mark{"columns: k_phi1, k_phi2 of gains (84)", {{Gains::paper84().k1[kChPhi], Gains::paper84().k2[kChPhi]}}};
  f.blocks = {grid_block, boundary(true), boundary(false), mark};
  f.body = "set xlabel 'k_phi1 (dimensionless)'\nset ylabel 'k_phi2 [rad/s^2]'\nset xrange [-1.2:1.2]\nset yrange [0:20]\n"
           "set cbrange [0:3]\nset cblabel 'ZOH spectral radius'\neval palette_radius\nunset grid\n"
           "set bmargin (mp_bottom + mp_legend)\neval key_strip\n"
           "set title " + q("phi channel, lambda_phi of (84), t_s = 5 ms: spectral radius under zero-order hold") + "\n"
           "plot data index 0 using 1:2:3 with image notitle, "
           "data index 1 using 1:2 with points " + ls(lsBoundary) + " title 'ZOH radius = 1', "
           "data index 2 using 1:2 with points " + ls(lsBoundary2) + " title 'Euler radius = 1', "
           "data index 3 using 1:2 with points " + ls(lsDesignPoint) + " title 'gains (84)'\n";
  return f;
}

}  // namespace

// Per gain set: Euler band, certified band, witness and nominal max|S| against t_s, log-log,
// one panel per channel, with the fitted slopes in the key (certificates.hpp).
Figure certificates_figure(const ReportData& d, const std::string& g) {
  Figure f{"certificates", "certificates_" + g, "Gains " + g + ": the Euler band, the certified band, the witness and the "
           "nominal max|S| against t_s, log-log, per channel, with the fitted slopes", 1200, 850, "", {}};
  char range[64];
  std::snprintf(range, sizeof range, "set xrange [%g:%g]\n", 0.8 * kGridSampleTimes[0], 1.25 * kGridSampleTimes[3]);
  std::string body = "set multiplot layout 2,2\nset logscale xy\nset format x '%g'\nset format y '%.0e'\n"
                     "set xlabel 't_s [s]'\nset key top left font ',9'\n" + std::string(range);
  for (int c = 0; c < 4; ++c) {
    DataBlock b{std::string("columns: t_s [s], Euler band, certified, witness, nominal max|S| (") +
                    (c == 0 ? "m/s" : "rad/s") + "; 0: none), channel " + kChannelNames[c],
                {}};
    for (const CertificateCell& cell : d.certificates.cells) {
      if (cell.gains != g) continue;
      for (const ChannelVerdict& v : cell.run.channels) {
        if (v.channel != c) continue;
        b.rows.push_back({cell.ts, v.euler_band.value_or(0.0), v.certificate.band.value_or(0.0),
                          v.falsifier ? v.falsifier->witness_band : 0.0, v.nominal_max});
      }
    }
    f.blocks.push_back(b);
    const char* names[4] = {"Euler band", "certified", "witness", "nominal"};
    body += std::string("set title '") + kChannelNames[c] + "'\nset ylabel '|S| [" + (c == 0 ? "m/s" : "rad/s") + "]'\nplot ";
    const BandSlopes* slopes = nullptr;
    for (const BandSlopes& s : d.certificates.slopes) {
      if (s.gains == g && s.channel == c) slopes = &s;
    }
    for (int k = 0; k < 4; ++k) {
      const std::optional<double> slope = slopes ? slopes->slope[static_cast<std::size_t>(k)] : std::nullopt;
      char key[64];
      if (slope) std::snprintf(key, sizeof key, "%s, slope %.2f", names[k], *slope);
      else std::snprintf(key, sizeof key, "%s", names[k]);
      body += std::string(k ? ", " : "") + "data index " + std::to_string(c) + " using 1:($" + std::to_string(k + 2) +
              " > 0 ? $" + std::to_string(k + 2) + " : 1/0) with linespoints " + ls(1 + k) + " dt " + std::to_string(1 + k) +
              " title " + q(key);
    }
    body += "\n";
  }
  f.body = body + "unset multiplot\n";
  return f;
}

// The repair (repair.hpp): per channel the certified band against t_s, log-log, of (84) with
// the Euler design, (84) and (86) with the zoh design and the tuned gains, beside (84)'s Euler
// band; a design whose certificate is undecided has no point there.
Figure repair_figure(const ReportData& d) {
  Figure f{"repair", "repair_bands", "The certified band against t_s per channel: (84) as designed (Euler), (84), (86) "
           "and the tuned gains with the law derived on the exact ZOH model, and (84)'s Euler band", 1200, 850, "", {}};
  char range[64];
  std::snprintf(range, sizeof range, "set xrange [%g:%g]\n", 0.8 * kGridSampleTimes[0], 1.25 * kGridSampleTimes[3]);
  std::string body = "set multiplot layout 2,2\nset logscale xy\nset format x '%g'\nset format y '%.0e'\n"
                     "set xlabel 't_s [s]'\nset key top left font ',9'\n" + std::string(range);
  const char* names[5] = {"(84) Euler design", "(84) zoh design", "(86) zoh design", "tuned, zoh design", "(84) Euler band"};
  for (int c = 0; c < 4; ++c) {
    DataBlock b{std::string("columns: t_s [s], certified band of (84) euler, (84) zoh, (86) zoh, tuned zoh, the Euler "
                            "band of (84) (") + (c == 0 ? "m/s" : "rad/s") + "; 0: none), channel " + kChannelNames[c], {}};
    for (double ts : kGridSampleTimes) {
      std::vector<double> row = {ts, 0, 0, 0, 0, 0};
      for (const RepairCell& cell : d.repair.cells) {
        if (cell.ts != ts || cell.gains == "scenario") continue;
        const int k = cell.gains == "tuned" ? 3 : cell.gains == "paper86" ? 2 : cell.design == DesignModel::zoh ? 1 : 0;
        row[static_cast<std::size_t>(k + 1)] = cell.ch[c].certified.value_or(0.0);
        if (k == 0) row[5] = cell.ch[c].euler_band.value_or(0.0);
      }
      b.rows.push_back(row);
    }
    f.blocks.push_back(b);
    body += std::string("set title '") + kChannelNames[c] + "'\nset ylabel '|S| [" + (c == 0 ? "m/s" : "rad/s") + "]'\nplot ";
    for (int k = 0; k < 5; ++k) {
      body += std::string(k ? ", " : "") + "data index " + std::to_string(c) + " using 1:($" + std::to_string(k + 2) +
              " > 0 ? $" + std::to_string(k + 2) + " : 1/0) with linespoints " + ls(1 + k) + " dt " + std::to_string(1 + k) +
              " title " + q(names[k]);
    }
    body += "\n";
  }
  f.body = body + "unset multiplot\n";
  return f;
}

std::vector<Figure> report_figures(const ReportData& d) {
  std::vector<Figure> out;
  for (const char* g : kGridGainSets) {
    const Shared flights = flights_file(d, g), windows = windows_file(d, g);
    for (Figure& f : paper_figures(d, g, flights)) out.push_back(std::move(f));
    out.push_back(hybrid_vs_euler(d, g, flights));
    for (int i = 0; i < 4; ++i) {
      out.push_back(sliding(d, g, i, flights, false));
      out.push_back(sliding(d, g, i, windows, true));
    }
    out.push_back(chattering(g, windows));
    out.push_back(fitness(d, g));
    out.push_back(admissibility(d, g));
  }
  if (d.ladder) out.push_back(one_step(d));
  if (!d.certificates.cells.empty()) {
    for (const char* g : kGridGainSets) out.push_back(certificates_figure(d, g));
  }
  if (!d.repair.cells.empty()) out.push_back(repair_figure(d));
  out.push_back(gain_map(d));
  return out;
}

}  // namespace vtol

namespace vtol {

// ---- vtolverify plot RUN_DIR: the figures of one simulate run, from its trajectory.csv ----

namespace {

// The QSM band of each sliding channel from the summary.json beside the run's CSV (as
// simulate wrote it: sliding_bands.<channel>.band, units of S); nullopt when the file, the
// field or the band is absent.
std::string three_digits(double v) {  // numbers in keys: three significant digits
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

std::vector<Figure> run_figures(const std::filesystem::path& csv_path, std::string& error) {
  const std::optional<RunFile> file = read_run_file(csv_path, error);
  if (!file) return {};
  const std::vector<std::array<double, 21>>& rows = file->rows;
  // One data file for the four figures.
  auto traj = std::make_shared<DataFile>();
  traj->name = "trajectory.dat";
  traj->var = "traj";
  traj->comment = "every sample of " + csv_path.string();
  traj->blocks.push_back(block("trajectory of " + csv_path.string(), rows));
  std::vector<Figure> out;
  auto fig = [&](const std::string& name, const std::string& caption, int h, const std::string& body) {
    out.push_back(Figure{"run", name, caption, 1200, h, body, {}, {traj}});
  };
  auto curve = [](int col, int style, const std::string& title) {
    return "traj using 1:" + std::to_string(col) + " with lines " + ls(style) + " title " + q(title);
  };
  fig("run_position", "Position x, y, z and the desired mission", 1050,
      grid(3, 1, "Position", false) + "set key top left\nset xlabel 't [s]'\n" +
      "set ylabel 'x [m]'\nplot " + curve(cXd, lsDesired, "x_d") + ", " + curve(cX, 1, "x") + "\n" +
      "set ylabel 'y [m]'\nplot " + curve(cYd, lsDesired, "y_d") + ", " + curve(cY, 1, "y") + "\n" +
      "set ylabel 'z [m]'\nplot " + curve(cZd, lsDesired, "z_d") + ", " + curve(cZ, 1, "z") + "\n");
  fig("run_attitude", "Attitude phi, theta, psi and the desired values", 1050,
      grid(3, 1, "Attitude", false) + "set key top left\nset xlabel 't [s]'\n" +
      "set ylabel 'phi [rad]'\nplot " + curve(cPhid, lsDesired, "phi_d") + ", " + curve(cPhi, 1, "phi") + "\n" +
      "set ylabel 'theta [rad]'\nplot " + curve(cThetad, lsDesired, "theta_d") + ", " + curve(cTheta, 1, "theta") + "\n" +
      "set ylabel 'psi [rad]'\nplot " + curve(cPsi, 1, "psi") + "\n");
  fig("run_inputs", "Applied thrust u_t and torques tau_phi, tau_theta, tau_psi", 1300,
      grid(4, 1, "Applied inputs", false) + "unset key\nset xlabel 't [s]'\n" +
      "set ylabel 'u_t [N]'\nplot " + curve(cUt, 1, "u_t") + "\n" +
      "set ylabel 'tau_phi [N m]'\nplot " + curve(cTauPhi, 1, "tau_phi") + "\n" +
      "set ylabel 'tau_theta [N m]'\nplot " + curve(cTauTheta, 1, "tau_theta") + "\n" +
      "set ylabel 'tau_psi [N m]'\nplot " + curve(cTauPsi, 1, "tau_psi") + "\n");
  // S per channel over its band +-b (qsm_band, shaded), labelled with the paper's symbols
  // (UTF-8 text: the terminals are noenhanced, so S_z is printed as written).
  const std::array<std::optional<double>, kChannelCount>& bands = file->bands;
  const char* const symbol[kChannelCount] = {"S_z", "S_φ", "S_θ", "S_ψ"};
  const char* const unit[kChannelCount] = {"m/s", "rad/s", "rad/s", "rad/s"};
  const int col[kChannelCount] = {cSz, cSphi, cStheta, cSpsi};
  std::string sliding = "set encoding utf8\n" + grid(4, 1, "Sliding variables and their QSM bands", false) +
                        "set key top right\nset xlabel 't [s]'\n";
  for (int c = 0; c < kChannelCount; ++c) {
    sliding += "set ylabel " + q(std::string(symbol[c]) + " [" + unit[c] + "]") + "\nplot ";
    if (bands[c]) {
      const std::string b = "b_" + std::string(kChannelNames[c]);
      sliding.insert(sliding.rfind("plot "), b + " = " + format_double(*bands[c]) + "\n");
      sliding += "traj using 1:(-" + b + "):(" + b + ") with filledcurves fc rgb '#9ecae1' fs solid 0.5 noborder title " +
                 q("±band " + three_digits(*bands[c]) + " " + unit[c]) + ", ";
    }
    sliding += curve(col[c], 1, symbol[c]) + "\n";
  }
  fig("run_sliding", "Sliding variables S_z, S_φ, S_θ, S_ψ with their QSM bands ±b (shaded, from summary.json)", 1300,
      sliding);
  return out;
}

}  // namespace vtol
