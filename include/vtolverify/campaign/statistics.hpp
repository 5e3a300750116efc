#pragma once
// Statistical guarantees for a campaign's cells: exact Clopper–Pearson bounds on a binomial
// probability, a cell's verdict against a target p* on P(failure), and the two sequential
// rules that stop a cell before `samples` runs once its verdict is reached.
//
// A run fails when its `success` is false. With k failures in n runs and alpha = 1 -
// confidence, a cell
//   meets     when the one-sided upper bound on P(failure) is <= p*,
//   violates  when the one-sided lower bound is > p*,
//   is undecided otherwise (at N runs).
// Fixed sample (rule off): over every recorded run, each bound at alpha; a verdict is wrong
// with probability <= alpha (P(meets | p > p*) <= P(upper < p) <= alpha, and likewise).
// Sequential rules read a cell's runs in sample order 0, 1, 2, ... and decide at the first n
// where the rule decides; later samples are not counted, whichever thread ran them:
//   exact  looks at n = n_min, 2 n_min, 4 n_min, ... (< samples) and at n = samples, where
//          n_min = ceil(ln alpha / ln(1 - p*)) is the first n at which zero failures could
//          give `meets` at alpha. Each of the L looks uses alpha / L (Bonferroni), so the
//          probability of any wrong verdict over all looks is <= L (alpha / L) = alpha.
//   sprt   Wald's SPRT of H0: p = p0 = p*/2 against H1: p = p1 = p*, with error rates
//          alpha = beta = 1 - confidence, after every run: the log-likelihood ratio
//          Lambda_n = k ln(p1/p0) + (n - k) ln((1 - p1)/(1 - p0)) against ln A, A = (1 -
//          beta)/alpha (accept H1: violates) and ln B, B = beta/(1 - alpha) (accept H0:
//          meets). Wald's bounds: P(violates | p <= p0) <= alpha/(1 - beta) and P(meets | p
//          >= p1) <= beta/(1 - alpha); (p0, p1) is the indifference region, where either
//          verdict may come.
#include <optional>
#include <utility>
#include <vector>

#include "vtolverify/campaign/description.hpp"

namespace vtol {

/// One-sided Clopper–Pearson upper bound on a binomial probability from k events in n
/// trials (0 <= k <= n, n >= 1): the p with P_p(X <= k) = alpha, 1 when k = n. It is >= the
/// true probability with probability >= 1 - alpha. alpha in (0, 1).
double clopper_pearson_upper(long k, long n, double alpha);
/// One-sided lower bound: the p with P_p(X >= k) = alpha, 0 when k = 0.
double clopper_pearson_lower(long k, long n, double alpha);
/// The two-sided interval at `confidence` (each bound at alpha = (1 - confidence) / 2);
/// [0, 1] for n = 0.
std::pair<double, double> clopper_pearson_interval(long k, long n, double confidence);

enum class Verdict { none, meets, violates, undecided };
const char* to_string(Verdict v);  // "" (no target), "meets", "violates", "undecided"

/// ceil(ln alpha / ln(1 - target)): the smallest n whose upper bound at alpha after zero
/// failures is <= target ((1 - target)^n <= alpha).
long exact_first_look(double target, double alpha);

// A campaign's target test, prepared once for its number of samples per cell.
struct TargetTest {
  bool active = false;               // a target is set
  SequentialRule rule = SequentialRule::off;
  double target = 0.0, alpha = 0.0;  // p*, and 1 - confidence
  long samples = 0;
  std::vector<long> looks;           // exact: the n at which the rule looks, increasing
  double look_alpha = 0.0;           // exact: alpha / looks.size()
  double p0 = 0.0, p1 = 0.0;         // sprt: H0 and H1
  double log_a = 0.0, log_b = 0.0;   // sprt: ln((1 - beta)/alpha), ln(beta/(1 - alpha))
};
TargetTest target_test(const SuccessCriteria& s, long samples);

// The verdict on k failures in n runs from the one-sided bounds at `alpha`.
struct CellVerdict {
  Verdict verdict = Verdict::none;
  long runs = 0, failures = 0;           // N and k
  double alpha = 0.0;                    // of each one-sided bound
  std::optional<double> upper, lower;    // on P(failure); undefined for n = 0
};
CellVerdict bound_verdict(double target, long k, long n, double alpha);

// One cell's outcomes by sample index, followed along the contiguous prefix of recorded
// samples 0 .. prefix-1; `verdict` is meets or violates once the rule has decided at n =
// prefix, after which the prefix no longer moves.
struct CellSequence {
  std::vector<signed char> outcome;  // per sample: -1 not recorded, 0 success, 1 failure
  long prefix = 0, failures = 0;
  Verdict verdict = Verdict::undecided;
  explicit CellSequence(long samples = 0) : outcome(static_cast<std::size_t>(samples), -1) {}
  void record(long sample, bool failed) {
    if (sample >= 0 && sample < static_cast<long>(outcome.size())) outcome[static_cast<std::size_t>(sample)] = failed;
  }
};

/// Moves `cell` along its recorded prefix, applying the sequential rule of `t` at each new
/// n, and says whether the cell is decided (its later samples need not run). Never true for
/// rule off or without a target.
bool cell_decided(const TargetTest& t, CellSequence& cell);

/// The verdict of a cell after cell_decided: N = the decision's n, or the prefix when
/// undecided; the bounds at look_alpha (exact) or alpha (sprt, where they do not decide).
CellVerdict sequence_verdict(const TargetTest& t, const CellSequence& cell);

}  // namespace vtol
