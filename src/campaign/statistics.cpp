// Clopper–Pearson bounds (Boost.Math), a cell's verdict against its target on P(failure),
// and the sequential rules `exact` (Bonferroni over doubling looks) and `sprt` (Wald).
#include <algorithm>
#include <cmath>

#include <boost/math/distributions/binomial.hpp>

#include "vtolverify/campaign/statistics.hpp"

namespace vtol {

namespace {

using Binomial = boost::math::binomial_distribution<double>;

}  // namespace

// Boost's `probability` argument is the one-sided alpha: the largest acceptable probability
// that the true value lies above the upper bound (below the lower one); the method is the
// default, Binomial::clopper_pearson_exact_interval. Here the "successes" are the events
// counted, k.
double clopper_pearson_upper(long k, long n, double alpha) {
  return Binomial::find_upper_bound_on_p(static_cast<double>(n), static_cast<double>(k), alpha);
}

double clopper_pearson_lower(long k, long n, double alpha) {
  return Binomial::find_lower_bound_on_p(static_cast<double>(n), static_cast<double>(k), alpha);
}

std::pair<double, double> clopper_pearson_interval(long k, long n, double confidence) {
  if (n <= 0) return {0.0, 1.0};
  const double half_alpha = 0.5 * (1.0 - confidence);  // two-sided: alpha / 2 in each tail
  return {clopper_pearson_lower(k, n, half_alpha), clopper_pearson_upper(k, n, half_alpha)};
}

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::meets: return "meets";
    case Verdict::violates: return "violates";
    case Verdict::undecided: return "undecided";
    case Verdict::none: break;
  }
  return "";
}

long exact_first_look(double target, double alpha) {
  // Zero failures in n runs: the upper bound u solves (1 - u)^n = alpha, so u <= target
  // exactly when n >= ln alpha / ln(1 - target).
  const double n = std::ceil(std::log(alpha) / std::log1p(-target));
  return n < 1.0 ? 1L : n > 1e15 ? 1'000'000'000'000'000L : static_cast<long>(n);
}

TargetTest target_test(const SuccessCriteria& s, long samples) {
  TargetTest t;
  t.rule = s.sequential;
  t.alpha = 1.0 - s.confidence;
  t.samples = samples;
  if (!s.max_failure_probability) return t;
  t.active = true;
  t.target = *s.max_failure_probability;
  if (t.rule == SequentialRule::exact) {
    for (long n = exact_first_look(t.target, t.alpha); n < samples; n *= 2) t.looks.push_back(n);
    t.looks.push_back(samples);
    t.look_alpha = t.alpha / static_cast<double>(t.looks.size());  // Bonferroni over the planned looks
  } else if (t.rule == SequentialRule::sprt) {
    t.p1 = t.target;
    t.p0 = 0.5 * t.target;
    const double beta = t.alpha;
    t.log_a = std::log((1.0 - beta) / t.alpha);
    t.log_b = std::log(beta / (1.0 - t.alpha));
  }
  return t;
}

CellVerdict bound_verdict(double target, long k, long n, double alpha) {
  CellVerdict v;
  v.runs = n;
  v.failures = k;
  v.alpha = alpha;
  v.verdict = Verdict::undecided;
  if (n <= 0) return v;
  v.upper = clopper_pearson_upper(k, n, alpha);
  v.lower = clopper_pearson_lower(k, n, alpha);
  if (*v.upper <= target) {
    v.verdict = Verdict::meets;
  } else if (*v.lower > target) {
    v.verdict = Verdict::violates;
  }
  return v;
}

namespace {

// The sequential rule's verdict after k failures in the first n runs.
Verdict decide_at(const TargetTest& t, long k, long n) {
  if (t.rule == SequentialRule::exact) {
    if (!std::binary_search(t.looks.begin(), t.looks.end(), n)) return Verdict::undecided;
    return bound_verdict(t.target, k, n, t.look_alpha).verdict;
  }
  // Wald's log-likelihood ratio of H1 against H0 over n Bernoulli runs with k failures.
  const double nk = static_cast<double>(n - k), kk = static_cast<double>(k);
  const double lambda = kk * std::log(t.p1 / t.p0) + nk * std::log((1.0 - t.p1) / (1.0 - t.p0));
  if (lambda >= t.log_a) return Verdict::violates;
  if (lambda <= t.log_b) return Verdict::meets;
  return Verdict::undecided;
}

}  // namespace

bool cell_decided(const TargetTest& t, CellSequence& cell) {
  if (!t.active || t.rule == SequentialRule::off) return false;
  const long size = std::min(t.samples, static_cast<long>(cell.outcome.size()));
  while (cell.verdict == Verdict::undecided && cell.prefix < size) {
    const signed char o = cell.outcome[static_cast<std::size_t>(cell.prefix)];
    if (o < 0) break;  // sample `prefix` is not recorded yet
    cell.failures += o;
    ++cell.prefix;
    cell.verdict = decide_at(t, cell.failures, cell.prefix);
  }
  return cell.verdict != Verdict::undecided;
}

CellVerdict sequence_verdict(const TargetTest& t, const CellSequence& cell) {
  if (!t.active) return CellVerdict{};
  const double alpha = t.rule == SequentialRule::exact ? t.look_alpha : t.alpha;
  CellVerdict v = bound_verdict(t.target, cell.failures, cell.prefix, alpha);
  v.verdict = cell.verdict;
  return v;
}

}  // namespace vtol
