// Benchmark of sign-off (docs/benchmark.md, "Sign-off"): the goals of `assess` and `tune`,
// reached or not, on two cases at the default requirements (model/requirements.hpp), or with
// the radius relaxed (--radius R):
//   A. a heavier vehicle: m = 2.5 kg, every disturbance bound x 1.5, gains (84), t_s = 10 ms;
//   B. the paper's case, gains (84), at t_s = 5, 10 and 12.5 ms.
// Per case: assess rejects (84) and proposes a repair; assessing the repair gives ok on every
// channel and outer axis (whole-loop certificate over the horizon, zeta, margins, the region);
// a second run proposes the same gains; tune and assess wall times. Output: Markdown on stdout.
// Usage: vtolverify_bench_signoff [--radius R] [--case A|B|all]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "vtolverify/studies/assess.hpp"
#include "vtolverify/rendering/assess_output.hpp"

using namespace vtol;

namespace {

struct Case {
  std::string name;
  Scenario s;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bool all_ok(const Assessment& a) {
  for (const ChannelAssessment& c : a.channels) {
    if (c.verdict != "ok") return false;
  }
  for (const OuterAssessment& o : a.outer) {
    if (o.verdict != "ok") return false;
  }
  return true;
}

std::string verdicts(const Assessment& a) {
  std::string v;
  for (const ChannelAssessment& c : a.channels) v += std::string(v.empty() ? "" : ", ") + kChannelNames[c.channel] + " " + c.verdict;
  for (const OuterAssessment& o : a.outer) v += ", " + o.axis + " " + o.verdict;
  return v;
}

// The first reason that is not ok, for the table.
std::string first_caution(const Assessment& a) {
  for (const ChannelAssessment& c : a.channels) {
    if (c.verdict != "ok") return std::string(kChannelNames[c.channel]) + ": " + c.reason;
  }
  for (const OuterAssessment& o : a.outer) {
    if (o.verdict != "ok") return o.axis + ": " + o.reason;
  }
  return "-";
}

bool same_gains(const Scenario& a, const Scenario& b) {
  const Gains &x = a.controller.gains, &y = b.controller.gains;
  for (int c = 0; c < kChannelCount; ++c) {
    if (x.lambda[c] != y.lambda[c] || x.k1[c] != y.k1[c] || x.k2[c] != y.k2[c]) return false;
  }
  return x.lambda_x1 == y.lambda_x1 && x.lambda_x2 == y.lambda_x2 && x.lambda_y1 == y.lambda_y1 && x.lambda_y2 == y.lambda_y2;
}

void run_case(const Case& k) {
  AssessOptions o;
  auto t0 = std::chrono::steady_clock::now();
  const Assessment first = run_assessment(k.s, o);
  const double t_assess = seconds_since(t0);
  const bool rejected = any_unsafe(first) || !all_ok(first);
  if (!first.tune) {
    std::printf("| %s | %s | no repair proposed | - | - | - | %.1f |\n", k.name.c_str(), rejected ? "yes" : "no", t_assess);
    return;
  }
  const Scenario& repaired = first.tune->result.tuned;
  const double t_tune = first.tune->seconds;
  t0 = std::chrono::steady_clock::now();
  const Assessment again = run_assessment(repaired, o);
  const double t_again = seconds_since(t0);
  const Assessment second = run_assessment(k.s, o);
  const bool same = second.tune && same_gains(second.tune->result.tuned, repaired);
  std::printf("| %s | %s | %s | %s | %s | %.1f | %.1f / %.1f |\n", k.name.c_str(), rejected ? "yes" : "no",
              all_ok(again) ? "ok everywhere" : verdicts(again).c_str(), all_ok(again) ? "-" : first_caution(again).c_str(),
              same ? "yes" : "no", t_tune, t_assess, t_again);
}

}  // namespace

int main(int argc, char** argv) {
  double radius = Requirements{}.spectral_radius;
  std::string which = "all";
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--radius") && i + 1 < argc) radius = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--case") && i + 1 < argc) which = argv[++i];
  }
  std::vector<Case> cases;
  if (which == "A" || which == "all") {
    Scenario s;
    s.plant.m = 2.5;
    s.sim.t_s = 0.01;
    for (ChannelDisturbance& d : s.disturbance.ch) d.amplitude *= 1.5;
    cases.push_back({"A: m 2.5 kg, d x 1.5, 10 ms", s});
  }
  if (which == "B" || which == "all") {
    for (double ts : {0.005, 0.01, 0.0125}) {
      Scenario s;
      s.sim.t_s = ts;
      char name[64];
      std::snprintf(name, sizeof name, "B: paper, %g ms", 1e3 * ts);
      cases.push_back({name, s});
    }
  }
  for (Case& k : cases) k.s.requirements.spectral_radius = radius;
  std::printf("# Sign-off (requirements: defaults, spectral_radius %g)\n\n", radius);
  std::printf("| case | (84) rejected | the repair assessed | first not ok | same repair twice | tune [s] | assess [s] (first / repair) |\n"
              "|---|---|---|---|---|---|---|\n");
  for (const Case& k : cases) run_case(k);
  return 0;
}
