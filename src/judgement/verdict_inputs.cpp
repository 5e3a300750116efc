// The inputs the verdict rules share with the report's tables (findings.hpp): the thresholds
// and their sensitivity (every rule evaluated again with each threshold moved by 20 %), and
// the per-case evidence of the band and the design model's adequacy.
#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "vtolverify/output/format.hpp"
#include "vtolverify/analysis/measures/qsm.hpp"
#include "vtolverify/judgement/findings.hpp"
#include "vtolverify/studies/grid.hpp"

namespace vtol {

const std::vector<ThresholdInfo>& threshold_list() {
  using T = VerdictThresholds;
  static const std::vector<ThresholdInfo> list = {
      {"saturation_share", &T::saturation_share, "", "share of samples with the input clamped above which a channel does not test its law", 1.0},
      {"crossing_rate", &T::crossing_rate, "", "sign-alternation rate the sgn crossing property needs", 1.0},
      {"chatter_reversal", &T::chatter_reversal, "", "share of reversing increments above which a torque chatters", 1.0},
      {"chatter_hf_power", &T::chatter_hf_power, "", "share of power in [0.8, 1] f_Nyquist above which a torque chatters", 1.0},
      {"trend_resolution", &T::trend_resolution, "points", "fitness step no larger than which a trend step is a tie"},
      {"tracking_error_share", &T::tracking_error_share, "points", "a state tracks when its fitness >= 100 - this"},
      {"psi_error_max", &T::psi_error_max, "rad", "psi tracks when max |psi| <= this"},
      {"bounded_ratio", &T::bounded_ratio, "", "max|S| / band below which a channel outside its band is bounded"},
      {"adequacy_ratio", &T::adequacy_ratio, "", "one-step S defect / band below which the Euler model is adequate"},
      {"small_offset_scale", &T::small_offset_scale, "",
       "scales F20's physically small initial offsets (0.1 m, 0.1 m/s, 0.05 rad), at which its flights are judged"},
      {"divergence_growth", &T::divergence_growth, "",
       "F20: a flight at a small offset diverges when its second half's largest position error exceeds this multiple of its first half's"},
      {"convergence_share", &T::convergence_share, "",
       "F20: it converges when its second half's largest position error is at most this share of its first half's", 1.0},
  };
  return list;
}

std::vector<ThresholdSensitivity> threshold_sensitivity(const ReportData& d, const VerdictThresholds& th) {
  const std::vector<Finding> base = evaluate_findings(d, th);
  std::vector<ThresholdSensitivity> out;
  for (const ThresholdInfo& t : threshold_list()) {
    ThresholdSensitivity s{t.name, th.*t.member, {}, {}};
    s.high = std::min(1.2 * s.value, t.cap);  // a share above 1 is no threshold: capped
    s.capped = 1.2 * s.value > t.cap;
    for (double f : {0.8, 1.2}) {
      VerdictThresholds moved = th;
      moved.*t.member = f < 1.0 ? 0.8 * s.value : s.high;
      const std::vector<Finding> fs = evaluate_findings(d, moved);
      for (std::size_t i = 0; i < fs.size() && i < base.size(); ++i) {
        if (fs[i].verdict == base[i].verdict) continue;
        (f < 1.0 ? s.change_low : s.change_high).push_back(base[i].id + " (" + base[i].verdict + " -> " + fs[i].verdict + ")");
      }
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<BandCase> band_cases(const ReportData& d, const VerdictThresholds& th, PlantKind plant, Feedforward ff,
                                 ControllerType ctl) {
  std::vector<BandCase> out;
  const double d_z = d.base.disturbance.bounds()[kChZ];
  std::optional<HoldTermBound> hold;  // A and J of the mission: the same for every cell
  for (const RunRecord& r : d.runs) {
    if (r.key.plant != plant || r.key.feedforward != ff || r.key.controller != ctl) continue;
    std::optional<double> sd;
    double eps = 0.0;
    if (plant == PlantKind::hybrid) {
      const Scenario s = cell_scenario(d.base, r.key);
      if (!hold) hold = z_hold_term_bound(s);
      const Gains& G = s.controller.gains;
      eps = hold_term_epsilon(G.lambda[kChZ], r.key.ts, hold->acc_max, hold->jerk_max);  // qsm.hpp
      sd = sampled_data_band(ctl, G.k1[kChZ], G.k2[kChZ], r.key.ts, d_z, eps);
    }
    for (const QsmResult& q : r.qsm) {
      BandCase c{&r, q.channel, q.band, q.channel == kChZ ? sd : std::nullopt, q.max_abs_after_reaching,
                 q.channel == kChZ ? eps : 0.0, ""};
      const bool left = q.verdict != "holds";  // fails, or never reached
      if (!q.band || r.chatter[q.channel].saturation_fraction > th.saturation_share) {
        c.bin = kBandBins[4];
      } else if (!left) {
        c.bin = r.status == RunStatus::ok ? kBandBins[0] : kBandBins[4];
      } else if (r.status != RunStatus::ok || q.verdict == "not reached") {
        c.bin = kBandBins[3];
      } else if (c.sampled_band && c.max_abs <= *c.sampled_band * (1.0 + 1e-9)) {
        c.bin = kBandBins[1];
      } else {
        c.bin = c.max_abs < th.bounded_ratio * (c.sampled_band ? *c.sampled_band : *q.band) ? kBandBins[2] : kBandBins[3];
      }
      out.push_back(c);
    }
  }
  return out;
}

std::vector<AdequacyCase> adequacy_cases(const ReportData& d) {
  std::vector<AdequacyCase> out;
  for (const CellMismatch& m : d.mismatch) {
    if (m.key.controller != ControllerType::dtqsmc || m.key.feedforward != Feedforward::consistent) continue;
    const RunRecord* r = find_run(d, m.key.gains, m.key.ts, PlantKind::hybrid, ControllerType::dtqsmc, Feedforward::consistent);
    for (int ch = 0; ch < kChannelCount; ++ch) {
      AdequacyCase a{m.key.gains, m.key.ts, ch, m.closed_loop.s_max[ch], r ? r->qsm[ch].band : std::nullopt, std::nullopt};
      if (a.band && *a.band > 0.0) a.ratio = a.defect / *a.band;
      out.push_back(a);
    }
  }
  return out;
}

}  // namespace vtol
