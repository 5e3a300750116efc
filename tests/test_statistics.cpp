// Campaign statistics: the Clopper–Pearson bounds against closed forms and a binomial CDF
// summed here, the exact and SPRT sequential rules against their hand-derived stopping
// points, the prefix rule of the aggregates, determinism over threads, and bad targets.
#define BOOST_TEST_MODULE statistics
#include <boost/test/unit_test.hpp>

#include "test_util.hpp"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "vtolverify/campaign/campaign.hpp"
#include "vtolverify/campaign/statistics.hpp"

using namespace vtol;
namespace fs = std::filesystem;

namespace vtol {
// For Boost.Test's messages.
std::ostream& operator<<(std::ostream& os, Verdict v) { return os << (v == Verdict::none ? "none" : to_string(v)); }
}  // namespace vtol

namespace {

fs::path scratch(const std::string& name) { return vtol::test::scratch_dir("statistics", name, true); }

fs::path write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

// ln P_p(X = i), X ~ Binomial(n, p), from lgamma.
double log_pmf(long i, long n, double p) {
  const double ni = static_cast<double>(n), ii = static_cast<double>(i);
  return std::lgamma(ni + 1) - std::lgamma(ii + 1) - std::lgamma(ni - ii + 1) + ii * std::log(p) +
         (ni - ii) * std::log1p(-p);
}

// P_p(lo <= X <= hi), summed in log space (log-sum-exp about the largest term).
double binomial_mass(long lo, long hi, long n, double p) {
  double top = -INFINITY;
  for (long i = lo; i <= hi; ++i) top = std::max(top, log_pmf(i, n, p));
  double sum = 0.0;
  for (long i = lo; i <= hi; ++i) sum += std::exp(log_pmf(i, n, p) - top);
  return std::exp(top + std::log(sum));
}

// The p in (0, 1) where the monotone f(p) crosses `level`, by bisection (100 halvings: the
// bracket shrinks below one ulp; the root is then as good as f's rounding allows).
template <class F>
double bisect(F f, double level, bool increasing) {
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    if ((f(mid) < level) == increasing) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

SuccessCriteria criteria(double target, double confidence, SequentialRule rule) {
  SuccessCriteria s;
  s.max_failure_probability = target;
  s.confidence = confidence;
  s.sequential = rule;
  return s;
}

// Feeds outcomes one run at a time (failed(i) for sample i) and returns the n at which the
// rule decides, or -1 if it has not decided after `samples`.
template <class Failed>
long decided_at(const TargetTest& t, Failed failed, Verdict& verdict) {
  CellSequence cell(t.samples);
  for (long i = 0; i < t.samples; ++i) {
    cell.record(i, failed(i));
    if (cell_decided(t, cell)) {
      verdict = cell.verdict;
      BOOST_TEST(cell.prefix == i + 1);
      return i + 1;
    }
  }
  verdict = cell.verdict;
  return -1;
}

}  // namespace

// k = 0: P_u(X = 0) = (1 - u)^n = alpha gives u = 1 - alpha^(1/n); k = n: P_l(X = n) = l^n =
// alpha gives l = alpha^(1/n). Boost inverts the incomplete beta function to about 1e-15
// relative; the closed forms are a pow and a subtraction: 1e-13 relative covers both.
BOOST_AUTO_TEST_CASE(clopper_pearson_matches_closed_forms_at_the_ends) {
  for (long n : {1L, 10L, 29L, 58L, 1000L}) {
    for (double alpha : {0.05, 0.0125, 0.001}) {
      BOOST_TEST_CONTEXT("n " << n << " alpha " << alpha) {
        const double up = 1.0 - std::pow(alpha, 1.0 / static_cast<double>(n));
        const double lo = std::pow(alpha, 1.0 / static_cast<double>(n));
        BOOST_TEST(std::abs(clopper_pearson_upper(0, n, alpha) - up) <= 1e-13 * up);
        BOOST_TEST(std::abs(clopper_pearson_lower(n, n, alpha) - lo) <= 1e-13 * lo);
        BOOST_TEST(clopper_pearson_lower(0, n, alpha) == 0.0);
        BOOST_TEST(clopper_pearson_upper(n, n, alpha) == 1.0);
      }
    }
  }
}

// Middle cases against a bisection on the binomial tails summed here: the upper bound u
// solves P_u(X <= k) = alpha, the lower l solves P_l(X >= k) = alpha. The sums carry a
// relative error of about 1e-13 (lgamma of arguments up to 200); at the roots the tails'
// slopes are >= 0.3 per unit p, so the roots move by < 1e-12: tolerance 1e-11.
BOOST_AUTO_TEST_CASE(clopper_pearson_matches_a_bisection_on_the_binomial_cdf) {
  struct Case {
    long k, n;
    double alpha;
  };
  for (const Case& c : {Case{7, 40, 0.05}, Case{3, 200, 0.0125}, Case{55, 60, 0.025}, Case{1, 5, 0.3}}) {
    BOOST_TEST_CONTEXT("k " << c.k << " n " << c.n << " alpha " << c.alpha) {
      const double u = bisect([&](double p) { return binomial_mass(0, c.k, c.n, p); }, c.alpha, false);
      const double l = bisect([&](double p) { return binomial_mass(c.k, c.n, c.n, p); }, c.alpha, true);
      BOOST_TEST(std::abs(clopper_pearson_upper(c.k, c.n, c.alpha) - u) <= 1e-11, clopper_pearson_upper(c.k, c.n, c.alpha) << " vs " << u);
      BOOST_TEST(std::abs(clopper_pearson_lower(c.k, c.n, c.alpha) - l) <= 1e-11, clopper_pearson_lower(c.k, c.n, c.alpha) << " vs " << l);
    }
  }
  // The two-sided interval at confidence 0.95 puts 0.025 in each tail.
  const auto [lo, hi] = clopper_pearson_interval(7, 40, 0.95);
  BOOST_TEST(std::abs(hi - bisect([](double p) { return binomial_mass(0, 7, 40, p); }, 0.025, false)) <= 1e-11);
  BOOST_TEST(std::abs(lo - bisect([](double p) { return binomial_mass(7, 40, 40, p); }, 0.025, true)) <= 1e-11);
  const auto [lo0, hi0] = clopper_pearson_interval(0, 0, 0.95);
  BOOST_TEST(lo0 == 0.0);
  BOOST_TEST(hi0 == 1.0);
}

// Wilson stays as it was (z = 1.96 whatever the confidence): k = 3, n = 20 by hand,
// [0.0523687, 0.3604189] to 7 digits (tests/test_campaign.cpp has the derivation).
BOOST_AUTO_TEST_CASE(wilson_is_unchanged) {
  const auto [lo, hi] = wilson_interval(3, 20);
  BOOST_TEST(std::abs(lo - 0.0523687) < 2e-7);
  BOOST_TEST(std::abs(hi - 0.3604189) < 2e-7);
}

// The exact rule, target 0.1 at 0.95 (alpha = 0.05), 500 samples:
//   n_min = ceil(ln 0.05 / ln 0.9) = ceil(-2.995732 / -0.1053605) = ceil(28.43) = 29;
//   looks 29, 58, 116, 232, 464 and 500: L = 6, each at alpha / 6 = 0.0083333.
// All successes: meets once 0.9^n <= 0.0083333, n >= ln(0.0083333) / ln 0.9 = -4.787492 /
// -0.1053605 = 45.44, so at the look 58 (at 29 the bound is 1 - 0.0083333^(1/29) = 0.152).
// All failures: at the look 29 the lower bound 0.0083333^(1/29) = 0.848 > 0.1: violates.
BOOST_AUTO_TEST_CASE(exact_rule_stops_at_the_first_deciding_look) {
  const TargetTest t = target_test(criteria(0.1, 0.95, SequentialRule::exact), 500);
  BOOST_TEST(exact_first_look(0.1, 0.05) == 29);
  BOOST_TEST(t.looks == (std::vector<long>{29, 58, 116, 232, 464, 500}), boost::test_tools::per_element());
  BOOST_TEST(std::abs(t.look_alpha - 0.05 / 6.0) <= 1e-17);
  Verdict v = Verdict::none;
  BOOST_TEST(decided_at(t, [](long) { return false; }, v) == 58);
  BOOST_TEST(v == Verdict::meets);
  BOOST_TEST(decided_at(t, [](long) { return true; }, v) == 29);
  BOOST_TEST(v == Verdict::violates);
  // A failure in every tenth run sits on the target: never decided, undecided at 500.
  BOOST_TEST(decided_at(t, [](long i) { return i % 10 == 9; }, v) == -1);
  BOOST_TEST(v == Verdict::undecided);
  // Without a sequential rule, nothing is ever decided early.
  CellSequence cell(500);
  for (long i = 0; i < 500; ++i) cell.record(i, false);
  BOOST_TEST(!cell_decided(target_test(criteria(0.1, 0.95, SequentialRule::off), 500), cell));
}

// SPRT, target 0.1: p0 = 0.05, p1 = 0.1, alpha = beta = 0.05, A = 0.95 / 0.05 = 19, B = 0.05
// / 0.95. A success adds ln(0.9 / 0.95) = -0.0540672 to Lambda, a failure ln 2 = 0.693147.
//   all successes: n ln(0.9/0.95) <= ln B: n = ceil(-2.944439 / -0.0540672) = ceil(54.46) = 55
//   all failures:  n ln 2 >= ln A:        n = ceil(2.944439 / 0.693147) = ceil(4.248) = 5
//   one failure first, then successes: ln 2 + (n - 1) ln(0.9/0.95) <= ln B:
//                  n - 1 = ceil(3.637586 / 0.0540672) = ceil(67.28) = 68, n = 69
BOOST_AUTO_TEST_CASE(sprt_stops_where_walds_boundaries_say) {
  const double alpha = 0.05, beta = 0.05, p0 = 0.05, p1 = 0.1;
  const double B = beta / (1 - alpha), A = (1 - beta) / alpha;
  const long n_succ = static_cast<long>(std::ceil(std::log(B) / std::log((1 - p1) / (1 - p0))));
  const long n_fail = static_cast<long>(std::ceil(std::log(A) / std::log(p1 / p0)));
  BOOST_TEST(n_succ == 55);
  BOOST_TEST(n_fail == 5);
  const TargetTest t = target_test(criteria(0.1, 0.95, SequentialRule::sprt), 1000);
  Verdict v = Verdict::none;
  BOOST_TEST(decided_at(t, [](long) { return false; }, v) == n_succ);
  BOOST_TEST(v == Verdict::meets);
  BOOST_TEST(decided_at(t, [](long) { return true; }, v) == n_fail);
  BOOST_TEST(v == Verdict::violates);
  BOOST_TEST(decided_at(t, [](long i) { return i == 0; }, v) == 69);
  BOOST_TEST(v == Verdict::meets);
  // Too few samples to reach a boundary: undecided at `samples`.
  const TargetTest short_test = target_test(criteria(0.1, 0.95, SequentialRule::sprt), 40);
  BOOST_TEST(decided_at(short_test, [](long) { return false; }, v) == -1);
  BOOST_TEST(v == Verdict::undecided);
}

namespace {

// A one-cell campaign of `samples` runs with a target (never flown: the rows are made here).
Campaign target_campaign(const fs::path& dir, long samples, const std::string& rule) {
  return load_campaign(write(dir / "c.toml", "[campaign]\nname = \"target\"\nsamples = " + std::to_string(samples) +
                                                 "\n[success]\nmax_failure_probability = 0.1\nsequential = \"" + rule +
                                                 "\"\n")
                           .string());
}

RunRow row(long sample, bool success) {
  RunRow r;
  r.run = sample;
  r.cell = 0;
  r.sample = sample;
  r.status = success ? "ok" : "nonfinite";
  r.success = success;
  return r;
}

}  // namespace

// The aggregates count the samples 0 .. N-1 before the decision, whatever else is recorded:
// all successes decide at 58 (as above), so a failure at sample 70 and the other rows past 58
// are not counted; a missing sample stops the prefix there, undecided.
BOOST_AUTO_TEST_CASE(aggregates_count_the_sample_prefix_up_to_the_decision) {
  const fs::path root = scratch("prefix");
  const Campaign c = target_campaign(root, 500, "exact");
  std::vector<RunRow> rows;
  for (long i = 0; i < 100; ++i) rows.push_back(row(i, i != 70));
  const CellStats st = aggregate(c, rows).at(0);
  BOOST_TEST(st.runs == 58);
  BOOST_TEST(st.successes == 58);
  BOOST_TEST(st.worst_status == "ok");
  BOOST_TEST(st.target.verdict == Verdict::meets);
  BOOST_TEST(st.target.runs == 58);
  BOOST_TEST(st.target.failures == 0);
  BOOST_TEST(st.runs_saved == 500 - 58);
  BOOST_TEST(st.runs_ignored == 100 - 58);
  BOOST_TEST(st.settled);
  // The bounds reported are those that decided: at alpha / 6 after 0 failures in 58.
  BOOST_TEST(std::abs(*st.target.upper - (1.0 - std::pow(0.05 / 6.0, 1.0 / 58.0))) <= 1e-13);
  // Sample 21 missing: the prefix is 0 .. 20, no look reached.
  rows.erase(rows.begin() + 21);
  const CellStats gap = aggregate(c, rows).at(0);
  BOOST_TEST(gap.target.verdict == Verdict::undecided);
  BOOST_TEST(gap.runs == 21);
  BOOST_TEST(gap.runs_saved == 0);
  BOOST_TEST(!gap.settled);
  // Without a sequential rule every recorded run counts, the verdict at alpha itself: 1
  // failure in 99, upper bound 0.047 <= 0.1.
  const Campaign off = target_campaign(root / "off", 500, "off");
  const CellStats all = aggregate(off, rows).at(0);
  BOOST_TEST(all.runs == 99);
  BOOST_TEST(all.target.failures == 1);
  BOOST_TEST(all.target.alpha == 1.0 - 0.95);
  BOOST_TEST(all.target.verdict == Verdict::meets);
  BOOST_TEST(!all.settled);  // 99 of 500 samples
}

namespace {

// Short flights (0.2 s, 40 samples at 5 ms, about 1 ms each) with sensor noise large
// enough (x 30) that the maximum position error spreads over 2 .. 8 mm: with 4.5 mm
// allowed, the noisy cells fail in about half their runs, the quiet ones never.
std::string noisy_campaign(const std::string& rule) {
  return "[campaign]\nname = \"seq\"\nscenario = \"base.toml\"\nseed = 1\nsamples = 40\nreference_check = false\n"
         "[axes]\nt_s = [0.005]\ndisturbance = [\"random\", \"worst\", \"constant\"]\nnoise_scale = [1.0, 30.0]\n"
         "[sensor]\nnoise_position = 1e-4\nnoise_attitude = 1e-5\n"
         "[success]\nmax_position_error = 4.5e-3\nmax_failure_probability = 0.3\nsequential = \"" + rule + "\"\n";
}

using vtol::test::read_csv;

}  // namespace

// The same sequential campaign on 1 and on 2 threads: identical cells.csv (verdicts and N
// included). One thread runs each cell exactly to its decision; every quiet cell (no
// failure) stops where the hand-derived rule says: exact, target 0.3, 40 samples: n_min =
// ceil(ln 0.05 / ln 0.7) = 9, looks 9, 18, 36, 40 at 0.0125, 0.7^n <= 0.0125 from n = 12.3:
// N = 18; sprt: ceil(ln(0.05/0.95) / ln(0.7/0.85)) = ceil(15.17) = 16.
BOOST_AUTO_TEST_CASE(sequential_campaigns_do_not_depend_on_thread_count) {
  const std::map<std::string, long> quiet_n = {{"exact", 18}, {"sprt", 16}};
  for (const auto& [rule, want_n] : quiet_n) {
    BOOST_TEST_CONTEXT(rule) {
      const fs::path root = scratch("threads_" + rule);
      write(root / "base.toml", "[simulation]\nT = 0.2\n");
      const Campaign c = load_campaign(write(root / "c.toml", noisy_campaign(rule)).string());
      CampaignOptions one, two;
      one.jobs = 1;
      two.jobs = 2;
      one.progress = two.progress = one.figures = two.figures = false;
      const CampaignOutcome o1 = run_campaign(c, root / "one", one), o2 = run_campaign(c, root / "two", two);
      BOOST_TEST(o1.complete);
      BOOST_TEST(o2.complete);
      BOOST_TEST(o1.not_needed > 0);
      const std::string csv1 = vtol::test::slurp(root / "one" / "cells.csv");
      BOOST_TEST(csv1 == vtol::test::slurp(root / "two" / "cells.csv"));
      const auto cells = read_csv(root / "one" / "cells.csv");
      BOOST_TEST_REQUIRE(cells.size() == 6u);
      long used = 0, quiet = 0;
      for (const auto& cell : cells) {
        used += std::stol(cell.at("verdict_runs"));
        BOOST_TEST_MESSAGE(rule << " cell " << cell.at("cell") << ": " << cell.at("verdict") << " at " << cell.at("verdict_runs")
                                << " runs, " << cell.at("failures") << " failures");
        if (cell.at("failures") == "0" && cell.at("verdict") == "meets") {
          ++quiet;
          BOOST_TEST(cell.at("verdict_runs") == std::to_string(want_n));
          BOOST_TEST(cell.at("runs_saved") == std::to_string(40 - want_n));
        }
      }
      BOOST_TEST(quiet == 3);  // the three cells at noise_scale 1
      // The driver takes a SIMD vector's worth of runs (at most 8) at a time, so even one
      // thread may run up to 7 runs of a cell past its decision; they are never counted.
      const long recorded = static_cast<long>(read_runs(root / "one" / "runs.csv").size());
      BOOST_TEST(recorded >= used);
      BOOST_TEST(recorded <= used + 6 * 7);
      BOOST_TEST(o1.ran + o1.not_needed == c.run_count());
      // A killed campaign resumed on two threads ends with the same cells.
      CampaignOptions cut = two;
      cut.stop_after = 7;
      run_campaign(c, root / "cut", cut);
      BOOST_TEST(run_campaign(c, root / "cut", two).complete);
      BOOST_TEST(vtol::test::slurp(root / "cut" / "cells.csv") == csv1);
    }
  }
}

// Each new key out of range: exit 2, the message naming the key and where it was set.
BOOST_AUTO_TEST_CASE(bad_targets_exit_2_naming_the_key) {
  const fs::path root = scratch("bad");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"max_failure_probability = 0.0", "key 'success.max_failure_probability' must be in (0, 1)"},
      {"max_failure_probability = 1.0", "key 'success.max_failure_probability' must be in (0, 1)"},
      {"max_failure_probability = -0.2", "key 'success.max_failure_probability' must be in (0, 1)"},
      {"max_failure_probability = \"low\"", "success.max_failure_probability"},
      {"max_failure_probability = 0.1\nconfidence = 1.0", "key 'success.confidence' must be in (0, 1)"},
      {"max_failure_probability = 0.1\nconfidence = 0", "key 'success.confidence' must be in (0, 1)"},
      {"max_failure_probability = 0.1\nconfidence = 95", "key 'success.confidence' must be in (0, 1)"},
      {"max_failure_probability = 0.1\nsequential = \"bayes\"", "key 'success.sequential' has value 'bayes'; expected one of: off, exact, sprt"},
      {"sequential = \"sprt\"", "key 'success.sequential' is 'sprt', which needs the target"},
  };
  for (const auto& [keys, needle] : cases) {
    BOOST_TEST_CONTEXT(keys) {
      const fs::path file = write(root / "bad.toml", "[campaign]\nsamples = 2\n[success]\n" + keys + "\n");
      const auto r = vtol::test::run_shell(std::string(VTOLVERIFY_EXE) + " campaign --config " + file.string() +
                                           " --out " + (root / "out").string() + " 2>&1");
      BOOST_TEST(r.status == 2);
      BOOST_TEST(r.output.find(needle) != std::string::npos, r.output);
      BOOST_TEST(r.output.find(file.string() + ":") != std::string::npos, r.output);  // file and line
      BOOST_TEST(!fs::exists(root / "out"));  // nothing ran
    }
  }
}
