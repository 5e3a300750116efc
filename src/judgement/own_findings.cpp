// The suite's own findings (suite = true in the registry, findings.cpp): the proof over every
// disturbance, the repair by the zoh design, and the tuned gains against the paper's.
#include "judgement/own_findings.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include "vtolverify/output/format.hpp"

namespace vtol {

// F21: the band of the reaching law on the true plant, for every admissible disturbance
// (certificates.hpp): fails when a witness leaves the Euler band in any cell, holds when
// every cell's certified band is within it, not testable otherwise.
FindingVerdict band_for_every_disturbance(const ReportData& d) {
  const CertificatesData& cd = d.certificates;
  const std::string rule =
      "per cell of the grid and sliding channel (DTQSMC, consistent feed-forward, true plant): holds when the certified "
      "band is within the Euler band in every one, fails when a falsifier's witness exceeds it in any, not testable "
      "otherwise";
  if (!cd.options.enabled || cd.cells.empty()) return {"not testable", "The certificates were not run.", "", rule};
  int held = 0, failed = 0, undecided = 0;
  std::array<int, 3> grade{};  // refuted by a witness of < 1.5, 1.5-10, > 10 times the band
  double worst = 0.0, least = INFINITY;
  std::string worst_where, least_where;
  for (const CertificateCell& c : cd.cells) {
    for (const ChannelVerdict& v : c.run.channels) {
      if (v.verdict.rfind("holds", 0) == 0) ++held;
      else if (v.verdict.rfind("fails", 0) == 0) ++failed;
      else ++undecided;
      if (!v.falsifier || !v.euler_band) continue;
      const double ratio = v.falsifier->witness_band / *v.euler_band;
      if (v.verdict.rfind("fails", 0) == 0) ++grade[ratio < 1.5 ? 0 : ratio <= 10.0 ? 1 : 2];
      const std::string where = c.gains + " t_s = " + ts_str(c.ts) + " s " + kChannelNames[v.channel];
      if (ratio > worst) {
        worst = ratio;
        worst_where = where;
      }
      if (v.verdict.rfind("fails", 0) == 0 && ratio < least) {
        least = ratio;
        least_where = where;
      }
    }
  }
  const std::string verdict = failed > 0 ? "fails" : (undecided > 0 ? "not testable" : "holds");
  // The ratio leads: a 6 % excess and an 890-fold one are not the same failure.
  std::string headline;
  if (failed > 0) {
    headline = "Witnesses reach " + fmt(least, "%.3g") + " (" + least_where + ") to " + fmt(worst, "%.3g") + " (" +
               worst_where + ") times the Euler band: " + std::to_string(grade[0]) + " channel-cells by less than 1.5 x, " +
               std::to_string(grade[1]) + " by 1.5-10 x, " + std::to_string(grade[2]) + " by more than 10 x. ";
  }
  headline += "Of " + std::to_string(held + failed + undecided) + " channel-cells, " + std::to_string(held) +
              " certified within the Euler band, " + std::to_string(failed) + " refuted by a replayable witness, " +
              std::to_string(undecided) + " undecided.";
  if (failed > 0) {
    headline += " Under the hold the disturbance enters the position too, int (1 + lambda s) delta, which the Euler "
                "model leaves out.";
  }
  return {verdict, headline, "Section 5c has every cell, the certified bands and the witnesses.", rule};
}

// F22: the repair of (84) by the law derived on the exact ZOH model (repair.hpp): holds when,
// at every grid t_s >= 5 ms and on every channel, nothing saturates, no torque flips sign in
// more than 5 % of the samples and max|S| stays within the band the held disturbance allows:
// beta times the Euler band, beta = 1 + lambda t_s / 2. Under the hold a disturbance enters
// S(k+1) as int_0^t_s (1 + lambda s) delta ds, up to t_s beta d, where the Euler model has
// t_s d, so no law meets the Euler band itself against the worst disturbance (on z, nearly
// deadbeat, the band is that one step).
constexpr double kRepairFlipRate = 0.05;

FindingVerdict zoh_design_repairs_84(const ReportData& d) {
  const std::string rule = "gains (84), zoh design, t_s = 5, 10, 12.5 ms, every channel: holds when no input saturates, "
                           "no torque flips sign in more than 5 % of the samples and max|S| <= beta x the Euler band "
                           "(beta = 1 + lambda t_s / 2: the held disturbance's t_s beta d per step); fails when any "
                           "does; not testable when the repair was not run";
  const RepairData& r = d.repair;
  if (!r.options.enabled || r.cells.empty()) return {"not testable", "The repair was not run.", "", rule};
  int checked = 0;
  std::vector<std::string> bad;
  double worst_cert = 0.0, base_sat = 0.0;
  for (const RepairCell& c : r.cells) {
    if (c.gains != "paper84" || c.ts < 0.005 - 1e-12) continue;
    for (int ch = 0; ch < 4; ++ch) {
      const RepairChannel& x = c.ch[static_cast<std::size_t>(ch)];
      if (c.design == DesignModel::euler) {
        base_sat = std::max(base_sat, x.saturation_share);
        continue;
      }
      ++checked;
      const std::string where = ts_str(c.ts) + " s " + kChannelNames[ch];
      if (x.saturation_share > 0.0) bad.push_back(where + " saturates " + fmt(100.0 * x.saturation_share, "%.2g") + " %");
      if (ch != kChZ && x.sign_flip_rate > kRepairFlipRate) {
        bad.push_back(where + " flips sign in " + fmt(100.0 * x.sign_flip_rate, "%.2g") + " %");
      }
      const double beta = 1.0 + Gains::paper84().lambda[ch] * c.ts / 2.0;
      if (!x.euler_band || x.max_abs_S > beta * *x.euler_band) bad.push_back(where + " leaves beta x the Euler band");
      if (x.certified && x.euler_band) worst_cert = std::max(worst_cert, *x.certified / (beta * *x.euler_band));
    }
  }
  if (checked == 0) return {"not testable", "No cell of (84) with the zoh design at t_s >= 5 ms finished.", "", rule};
  const std::string verdict = bad.empty() ? "holds" : "fails";
  std::string headline = "Of " + std::to_string(checked) + " channel-cells of (84) with the zoh design at t_s >= 5 ms, " +
                         std::to_string(checked - static_cast<int>(bad.size())) + " meet every criterion" +
                         (bad.empty() ? "" : "; failing: " + join(bad)) + ". As the paper designs it, (84) saturates " +
                         "up to " + fmt(100.0 * base_sat, "%.3g") + " % of the samples there.";
  if (worst_cert > 0.0) headline += " The largest certified band is " + fmt(worst_cert, "%.5g") + " times beta x the Euler band.";
  return {verdict, headline, "Section 5d has every cell.", rule};
}

// F23: the tuned gains against the better of (84), (86) with the same (zoh) design.
FindingVerdict tuned_gains_beat_the_paper(const ReportData& d) {
  const std::string rule = "per grid t_s and channel, zoh design: holds when the tuned gains' certified band is no larger "
                           "than the smaller certified band of (84) and (86) (or when neither is certified) everywhere, "
                           "fails when it is larger anywhere, not testable when a tuned channel is undecided";
  const RepairData& r = d.repair;
  if (!r.options.enabled || r.cells.empty()) return {"not testable", "The repair was not run.", "", rule};
  int better = 0, worse = 0, undecided = 0;
  std::vector<std::string> factors;
  for (double ts : kGridSampleTimes) {
    const RepairCell *tuned = nullptr, *p84 = nullptr, *p86 = nullptr;
    for (const RepairCell& c : r.cells) {
      if (c.ts != ts || c.design != DesignModel::zoh) continue;
      (c.gains == "tuned" ? tuned : c.gains == "paper84" ? p84 : p86) = &c;
    }
    if (!tuned || !p84 || !p86) continue;
    double worst = 0.0;
    for (int ch = 0; ch < 4; ++ch) {
      const auto& t = tuned->ch[static_cast<std::size_t>(ch)].certified;
      const auto& a = p84->ch[static_cast<std::size_t>(ch)].certified;
      const auto& b = p86->ch[static_cast<std::size_t>(ch)].certified;
      if (!t) {
        ++undecided;
        continue;
      }
      const std::optional<double> best = a && b ? std::min(*a, *b) : (a ? a : b);
      if (!best || *t <= *best) ++better;
      else ++worse;
      if (best) worst = std::max(worst, *t / *best);
    }
    factors.push_back(ts_str(ts) + " s: " + fmt(worst, "%.3g"));
  }
  const std::string verdict = worse > 0 ? "fails" : (undecided > 0 || better == 0 ? "not testable" : "holds");
  return {verdict,
          "Of " + std::to_string(better + worse + undecided) + " channel-cells, the tuned band is no larger in " +
              std::to_string(better) + ", larger in " + std::to_string(worse) + ", undecided in " +
              std::to_string(undecided) + ". Largest tuned / better-of-(84),(86) per t_s: " + join(factors) + ".",
          "Section 5d has the gains and every band.", rule};
}

}  // namespace vtol
