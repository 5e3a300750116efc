// Benchmark of the repair (docs/benchmark.md, "Repair and tuning"): the goals of the law
// derived on the exact zero-order-hold model and of the gain search, reached or not.
//   1. Gains (84) with the zoh design on the true plant at t_s = 5, 10, 12.5 ms, every
//      channel: torque sign-flip rate <= 5 %, no saturation, max|S| <= the Euler-model band,
//      certified band <= 1.2 x the Euler band.
//   2. Gains tuned at t_s = 1, 5, 10, 12.5 ms: the certified band against the better of (84)
//      and (86) under the same actuator limits and design (the factor, per channel).
//   3. The largest t_s at which (84) stays admissible on the ZOH model, per design model
//      (sliding loops; admissible_ts to 1e-7 s).
// It runs the report's section 5d (repair.hpp) on the embedded defaults, so its numbers are
// the report's. Output: Markdown on stdout. Usage: vtolverify_bench_repair [--jobs N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "vtolverify/analysis/linear/admissibility.hpp"
#include "vtolverify/studies/grid.hpp"
#include "vtolverify/studies/repair.hpp"

using namespace vtol;

namespace {

std::string num(const std::optional<double>& v, const char* spec = "%.4g") {
  if (!v) return "—";
  char buf[64];
  std::snprintf(buf, sizeof buf, spec, *v);
  return buf;
}

const RepairCell* find(const RepairData& r, const char* gains, double ts, DesignModel dm) {
  for (const RepairCell& c : r.cells) {
    if (c.gains == gains && c.ts == ts && c.design == dm) return &c;
  }
  return nullptr;
}

void goal_paper_gains(const RepairData& r) {
  std::printf("## 1. Gains (84), zoh design, true plant\n\n"
              "| t_s [s] | channel | sign flips | saturated | max\\|S\\| / Euler band | certified / Euler band | reached |\n"
              "|---|---|---|---|---|---|---|\n");
  for (double ts : {0.005, 0.01, 0.0125}) {
    const RepairCell* c = find(r, "paper84", ts, DesignModel::zoh);
    if (!c) continue;
    for (int ch = 0; ch < 4; ++ch) {
      const RepairChannel& x = c->ch[static_cast<std::size_t>(ch)];
      const std::optional<double> in = x.euler_band ? std::optional<double>(x.max_abs_S / *x.euler_band) : std::nullopt;
      const std::optional<double> cert =
          x.certified && x.euler_band ? std::optional<double>(*x.certified / *x.euler_band) : std::nullopt;
      const bool ok = x.saturation_share == 0.0 && (ch == kChZ || x.sign_flip_rate <= 0.05) && in && *in <= 1.0 &&
                      cert && *cert <= 1.2;
      std::printf("| %g | %s | %.3g %% | %.3g %% | %s | %s | %s |\n", ts, kChannelNames[ch], 100.0 * x.sign_flip_rate,
                  100.0 * x.saturation_share, num(in, "%.3f").c_str(), num(cert, "%.3f").c_str(), ok ? "yes" : "no");
    }
  }
}

void goal_tuned(const RepairData& r) {
  std::printf("\n## 2. Tuned gains against the better of (84) and (86), zoh design\n\n"
              "| t_s [s] | channel | tuned certified | (84) | (86) | tuned / better | reached |\n|---|---|---|---|---|---|---|\n");
  for (double ts : kGridSampleTimes) {
    const RepairCell *t = find(r, "tuned", ts, DesignModel::zoh), *a = find(r, "paper84", ts, DesignModel::zoh),
                     *b = find(r, "paper86", ts, DesignModel::zoh);
    if (!t || !a || !b) continue;
    for (int ch = 0; ch < 4; ++ch) {
      const auto i = static_cast<std::size_t>(ch);
      const std::optional<double> x = t->ch[i].certified, p = a->ch[i].certified, q = b->ch[i].certified;
      const std::optional<double> best = p && q ? std::min(*p, *q) : (p ? p : q);
      const std::optional<double> f = x && best ? std::optional<double>(*x / *best) : std::nullopt;
      const bool ok = x && (!best || *x <= *best);
      std::printf("| %g | %s | %s | %s | %s | %s | %s |\n", ts, kChannelNames[ch], num(x).c_str(), num(p).c_str(),
                  num(q).c_str(), num(f, "%.3f").c_str(), ok ? "yes" : "no");
    }
  }
}

void goal_max_ts() {
  std::printf("\n## 3. Largest admissible t_s of (84) on the ZOH model (sliding loops)\n\n"
              "| design | z | phi | theta | psi | all |\n|---|---|---|---|---|---|\n");
  for (DesignModel dm : {DesignModel::euler, DesignModel::zoh}) {
    Scenario s;
    s.controller.design_model = dm;
    const std::vector<TsAdmissibility> a = admissible_ts(s, LoopModel::zoh, 1e-5, 0.1, 1e-4, 1e-7);
    std::printf("| %s |", to_string(dm));
    for (const TsAdmissibility& x : a) {
      // The first interval's end: the largest t_s up to which the gains stay admissible.
      if (x.admissible.empty()) std::printf(" none |");
      else std::printf(" %.4g ms%s |", 1e3 * x.admissible.front().hi, x.admissible.front().hi >= 0.1 ? " (range end)" : "");
    }
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  int jobs = 2;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--jobs") && i + 1 < argc) jobs = std::atoi(argv[++i]);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const RepairData r = run_repair(Scenario{}, RepairOptions{}, jobs, true);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("# Repair and tuning (embedded defaults: DTQSMC, consistent feed-forward, the paper's d)\n\n"
              "%zu cells in %.1f s on %d threads.\n\n", r.cells.size(), wall, jobs);
  goal_paper_gains(r);
  goal_tuned(r);
  goal_max_ts();
  return 0;
}
