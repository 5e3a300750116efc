#pragma once
// The report's findings: each claim of the paper (or, marked as such, beyond it) judged on
// the grid's results. A finding is one entry of a registry: its id, the claim, where the
// paper makes it, and a function from the report data to a verdict with its evidence.
// Adding a finding is adding an entry (findings.cpp); the report, report.json and
// findings.csv list every entry in registry order.
//
// Verdicts:
//   holds        the grid's numbers meet the claim under the finding's stated rule;
//   fails        they contradict it;
//   not testable the grid cannot decide it anywhere: the claim compares against published
//                digits of the paper's own mission (the suite flies a reconstruction,
//                errata E17), every cell of it is outside the law's validity (saturated), or
//                every step of a trend is below the declared resolution; the evidence says
//                which, and still shows the computed numbers;
//   erratum      the claim as printed is a slip that the paper's own proof contradicts (the
//                errata ledger's number is cited): kept in the list, not counted as failed.
// A claim made of several parts is judged part by part and combined: it fails when a part
// fails, else it is not testable when a part is, else it holds.
// Every number in an evidence text is computed from the data handed in, and every rule
// names the thresholds it used (VerdictThresholds, printed with their values).
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vtolverify/studies/grid.hpp"

namespace vtol {

// The thresholds the rules use, with their defaults. Each is printed with the verdicts that
// use it, and the report re-evaluates every finding with each scaled by 0.8 and 1.2.
struct VerdictThresholds {
  double saturation_share = 0.5;      // an input clamped on more than this share of samples: its law is not in force
  double crossing_rate = 0.99;        // sgn crossing property: sign-alternation rate after reaching at least this
  double chatter_reversal = 0.5;      // a torque chatters when its increments reverse on more than this share
  double chatter_hf_power = 0.5;      //   and more than this share of its power lies in [0.8, 1] f_Nyquist
  double trend_resolution = 0.01;     // percentage points: a fitness step no larger is a tie
  double tracking_error_share = 5.0;  // percentage points: a state tracks when its fitness (85) >= 100 - this
  double psi_error_max = 0.05;        // rad: psi (fitness undefined, psi_d = 0) tracks when max |psi| <= this
  double bounded_ratio = 10.0;        // max|S| / band below this: beyond the band but bounded; else diverged
  double adequacy_ratio = 0.1;        // one-step S(k+1) defect / band below this: the Euler model is adequate
  double small_offset_scale = 1.0;    // scales the physically small initial offsets of F20 (0.1 m, 0.1 m/s, 0.05 rad)
  double divergence_growth = 2.0;     // F20: second-half / first-half largest position error above this: diverges
  double convergence_share = 0.5;     // F20: at most this: converges (between the two: bounded)
};

struct ThresholdInfo {
  const char* name;
  double VerdictThresholds::*member;
  const char* unit;     // "" when dimensionless
  const char* meaning;  // one phrase
  double cap = 1e300;   // the largest meaningful value: 1 for a share or a rate
};

/// Every threshold, in the order of the struct.
const std::vector<ThresholdInfo>& threshold_list();

struct FindingVerdict {
  std::string verdict;   // holds | fails | not testable | erratum
  std::string headline;  // one sentence: the numbers that decide the verdict
  std::string details;   // the rest of the evidence (cells, examples), "" if none
  std::string rule;      // the rule that decided it, with the thresholds' values; "" if none
};

struct FindingRule {
  std::string id;         // "F1", "F2", ...: stable anchors, in the report's order
  std::string claim;      // as the paper states it (or the suite frames it, beyond the paper)
  std::string reference;  // equations, theorem or section of the paper
  std::function<FindingVerdict(const ReportData&)> evaluate;  // needs the complete grid
  // A rule that uses thresholds sets this instead of `evaluate`.
  std::function<FindingVerdict(const ReportData&, const VerdictThresholds&)> evaluate_with = nullptr;
  // The suite's own claim (the band for every disturbance, the repair, the tuned gains),
  // tallied apart from the paper's.
  bool suite = false;
};

struct Finding {
  std::string id, claim, reference, verdict;
  std::string headline, details, rule;  // as in FindingVerdict
  bool suite = false;                   // as in FindingRule
  std::string evidence() const {
    std::string e = details.empty() ? headline : headline + " " + details;
    return rule.empty() ? e : e + " Rule: " + rule;
  }
};

/// Every finding of the report, in order.
const std::vector<FindingRule>& finding_rules();

/// Each rule evaluated on `data` (a complete grid: data.complete()).
std::vector<Finding> evaluate_findings(const ReportData& data);
std::vector<Finding> evaluate_findings(const ReportData& data, const VerdictThresholds& th);

/// The report's findings: every variant judged (below), then the rules evaluated on `data`;
/// none on an incomplete grid (each needs all of it).
std::vector<Finding> report_findings(ReportData& data);

/// Each variant that ran (studies/variants.hpp) judged: its verdicts from its grid, which is
/// then released.
void judge_variants(ReportData& data);

/// Verdicts counted for the summary: a finding with verdict "erratum" is not a failed claim.
/// The paper's claims and the suite's own are counted apart (`suite`).
struct VerdictCounts {
  int holds = 0, fails = 0, not_testable = 0, errata = 0;
  int total() const { return holds + fails + not_testable + errata; }
};
VerdictCounts count_verdicts(const std::vector<Finding>& fs, bool suite);

// What moves when a threshold moves: the ids whose verdict differs from the one at the
// default when that threshold alone is scaled by 0.8 and by 1.2.
struct ThresholdSensitivity {
  std::string name;
  double value = 0.0;
  std::vector<std::string> change_low, change_high;  // "F8 (fails -> holds)"
  double high = 0.0;    // the value tried for 1.2x: 1.2 value, capped at the threshold's cap
  bool capped = false;  // 1.2 value exceeds the cap (a share of 1.188 no rate could meet)
};
std::vector<ThresholdSensitivity> threshold_sensitivity(const ReportData& data, const VerdictThresholds& th = {});

// The band claims per channel-run, binned (the rule of F6-F11):
//   within the Euler band        max|S| after reaching <= the reaching law's band (qsm.hpp);
//   within the sampled-data band z on the true plant only: beyond the Euler band but within
//                                the band with the hold term (qsm.hpp: sampled_data_band);
//   beyond, bounded              max|S| < bounded_ratio x the band that applies (the
//                                sampled-data one for z on the true plant, else the Euler one);
//   far beyond or diverged       max|S| >= bounded_ratio x that band, or the channel left its
//                                band in a run that stopped;
//   not testable                 its input saturated on more than saturation_share of the
//                                samples, no band exists, or the run stopped while the channel
//                                was inside its band (it is not counted as failed).
struct BandCase {
  const RunRecord* run = nullptr;
  int channel = 0;
  std::optional<double> band, sampled_band;  // units of S; sampled_band: z on the hybrid plant
  double max_abs = 0.0;
  double epsilon = 0.0;  // the hold-term bound of z (qsm.hpp), units of S_z; 0 off the hybrid plant
  std::string bin;  // one of kBandBins
};
inline constexpr const char* kBandBins[5] = {"within the Euler band", "within the sampled-data band",
                                             "beyond, bounded", "far beyond or diverged",
                                             "not testable"};
std::vector<BandCase> band_cases(const ReportData& d, const VerdictThresholds& th, PlantKind plant, Feedforward ff,
                                 ControllerType ctl);

// The design-model adequacy of F19 per cell and channel: the largest one-step change of
// S_c(k+1) between the true plant and the Euler model from the same state and input
// (ClosedLoopMismatch::s_max, DTQSMC, consistent feed-forward) over the channel's band.
struct AdequacyCase {
  std::string gains;
  double ts = 0.0;
  int channel = 0;
  double defect = 0.0;  // units of S
  std::optional<double> band;
  std::optional<double> ratio;  // defect / band (none without a band)
};
std::vector<AdequacyCase> adequacy_cases(const ReportData& d);

}  // namespace vtol
