// Campaign rows from the lane path against a second computation: the scalar simulator with
// the same scenario (run_scenario) and the trajectory analyses (compute_metrics, analyse_qsm,
// analyse_chattering with its FFT). And the rows' independence of the lane width, the runs
// they share a vector with and the thread count.
#define BOOST_TEST_MODULE campaign_lanes
#include <boost/test/unit_test.hpp>

#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "test_util.hpp"
#include "vtolverify/analysis/measures/chattering.hpp"
#include "vtolverify/analysis/measures/metrics.hpp"
#include "vtolverify/analysis/measures/qsm.hpp"
#include "vtolverify/campaign/campaign.hpp"
#include "vtolverify/campaign/rows.hpp"
#include "vtolverify/sim/simulator.hpp"

namespace utf = boost::unit_test;  // end_to_end: a flight-heavy case, run in the Release suite only

using namespace vtol;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) { return vtol::test::scratch_dir("lanes", name, true); }

// 2-s flights: both plants, both laws, the worst-case and random disturbances, dropped
// samples, mismatch; 3 runs a cell (vectors hold runs of several cells). Delay and jitter
// (hybrid only) are compared with the scalar simulator in test_lanes. t_s = 1 and 2 ms.
Campaign small(const fs::path& dir, const std::string& lanes) {
  std::ofstream(dir / "base.toml") << "[simulation]\nT = 2.0\n";
  std::ofstream(dir / "c.toml") << "[campaign]\nname = \"lanes\"\nscenario = \"base.toml\"\nseed = 5\nsamples = 3\n"
                                   "integrator = \"rk4\"\nreference_check = true\nlanes = "
                                << lanes << R"(
[axes]
t_s = [0.001, 0.002]
plant = ["hybrid", "euler"]
controller = ["dtqsmc", "dtsmc"]
disturbance = ["worst", "random"]
drop_probability = [0.0, 0.05]
mismatch = [0.0, 0.2]
)";
  return load_campaign((dir / "c.toml").string());
}

// A row as runs.csv holds it, wall time aside.
std::string row_line(RunRow r) {
  r.wall_s = 0.0;
  return format_run_row(r);
}

// The rows of a campaign run on `jobs` threads into `out`, sorted, one a line.
std::string campaign_rows(const Campaign& c, const fs::path& out, int jobs) {
  CampaignOptions o;
  o.jobs = jobs;
  o.progress = false;
  o.figures = false;
  run_campaign(c, out, o);
  std::vector<std::string> lines;
  for (const RunRow& r : read_runs(out / "runs.csv")) lines.push_back(row_line(r));
  std::sort(lines.begin(), lines.end());
  std::string all;
  for (const std::string& l : lines) all += l + "\n";
  return all;
}

int widest_lanes_here() {
  return __builtin_cpu_supports("avx512f") || (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) ? 8 : 1;
}

constexpr std::uint64_t kRecordedRowsChecksum = 0xf949712e6aec7992ULL;

}  // namespace

// Every row field against the scalar simulator and the trajectory analyses, with the widest
// lanes the CPU runs: the flight is simulate()'s bit for bit in every width (test_lanes)
// and the analyses sum in the same order, so they agree to the last bits (bound 1e-12
// relative); the torque power share is the online high-pass estimate against the FFT
// (design.md, Online analyses: measured 0.018 at most on these flights; bound 0.05).
BOOST_AUTO_TEST_CASE(rows_agree_with_the_scalar_simulator_and_analyses) {
  const fs::path dir = scratch("agree");
  const Campaign c = small(dir, "\"auto\"");
  std::vector<long> all(static_cast<std::size_t>(c.run_count()));
  for (long r = 0; r < c.run_count(); ++r) all[static_cast<std::size_t>(r)] = r;
  const std::vector<RunRow> rows = execute_runs(c, all);
  auto near = [](double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(b)); };
  double worst_share = 0.0;
  for (long run = 0; run < c.run_count(); ++run) {
    const RunRow& r = rows[static_cast<std::size_t>(run)];
    const Scenario s = run_scenario(c, run);
    const Trajectory t = simulate(s);
    const Metrics m = compute_metrics(t);
    BOOST_TEST_CONTEXT("run " << run) {
      BOOST_TEST(r.status == to_string(t.status));
      BOOST_TEST(r.samples_logged == static_cast<long>(t.samples.size()));
      BOOST_TEST(r.dropped == t.dropped);
      BOOST_TEST(near(r.fitness[5].value_or(-1), m.fitness_average.value_or(-1)));
      for (int i = 0; i < kTrackedCount; ++i) BOOST_TEST(near(r.max_abs_error[i], m.max_abs_error[i]));
      const DistVec d = s.disturbance.bounds();
      bool holds = t.status == RunStatus::ok;
      for (int ch = 0; ch < kChannelCount; ++ch) {
        const auto band = qsm_band(s.controller.type, s.controller.gains.k1[ch], s.controller.gains.k2[ch], s.sim.t_s, d[ch]);
        const QsmResult q = analyse_qsm(t, ch, band);
        BOOST_TEST(near(r.max_abs_S[ch], q.max_abs_after_reaching));
        BOOST_TEST(near(r.inside_fraction[ch], q.inside_fraction));
        holds = holds && q.verdict == "holds";
      }
      BOOST_TEST(r.band_holds == holds);
      const auto chat = analyse_chattering(t, s.sim.t_s);
      double share = 0.0, sat = 0.0;
      for (int i = 0; i < kInputDim; ++i) {
        sat = std::max(sat, chat[i].saturation_fraction);
        if (i != kUt) share = std::max(share, chat[i].nyquist_power_share);
      }
      BOOST_TEST(near(r.saturation_fraction, sat));
      BOOST_TEST(std::abs(r.torque_nyquist_share - share) <= 0.05);
      worst_share = std::max(worst_share, std::abs(r.torque_nyquist_share - share));
      if (r.sample == 0 && s.sim.plant == PlantKind::hybrid) {
        // The CVODE check: the same difference as between the CVODE and the scalar RK4
        // trajectories (the lane flight is that RK4 flight to round-off).
        Scenario ref = s;
        ref.sim.integrator = IntegratorKind::cvode;
        const double expected = max_position_difference(simulate(ref), t);
        BOOST_TEST(r.reference_diff_m.has_value());
        BOOST_TEST(std::abs(r.reference_diff_m.value_or(-1.0) - expected) <= 1e-12 + 1e-6 * expected);
      }
    }
  }
  BOOST_TEST_MESSAGE("largest |online share - FFT share|: " << worst_share);
}

// The same rows, field for field as written to runs.csv (wall time aside), whatever runs a
// vector holds and whatever unit flies them: each run alone (execute_run), all at once with
// 1, 4 and 8 lanes (8: AVX-512F where the CPU has it, else two AVX2 vectors), and the
// campaign on 1 and 2 threads. Every unit performs the same IEEE operations
// (docs/lanes.md), so the rows are byte-identical; the switching (sgn, worst-case) runs are
// included, where one last-bit difference would flip a sample's switch.
BOOST_AUTO_TEST_CASE(rows_do_not_depend_on_neighbours_width_or_threads, *utf::label("end_to_end")) {
  const fs::path dir = scratch("independent");
  const bool vectors = widest_lanes_here() == 8;
  const Campaign c1 = small(dir, "1");
  const Campaign c8 = small(dir, vectors ? "8" : "1"), c4 = small(dir, vectors ? "4" : "1");
  std::vector<long> all(static_cast<std::size_t>(c1.run_count()));
  for (long r = 0; r < c1.run_count(); ++r) all[static_cast<std::size_t>(r)] = r;
  const std::vector<RunRow> batch8 = execute_runs(c8, all), batch4 = execute_runs(c4, all);
  const std::vector<RunRow> batch1 = execute_runs(c1, all);
  for (long run = 0; run < c1.run_count(); ++run) {
    const std::string alone = row_line(execute_run(c8, run));
    const auto i = static_cast<std::size_t>(run);
    BOOST_TEST(alone == row_line(batch8[i]), "run " << run);
    BOOST_TEST(alone == row_line(batch4[i]), "run " << run);
    BOOST_TEST(alone == row_line(batch1[i]), "run " << run);
  }
  std::vector<std::string> csv;
  for (const Campaign* c : {&c8, &c1}) {
    for (int jobs : {1, 2}) csv.push_back(campaign_rows(*c, dir / ("out" + std::to_string(csv.size())), jobs));
  }
  for (std::size_t i = 1; i < csv.size(); ++i) BOOST_TEST(csv[0] == csv[i], "campaign " << i);
}

// A machine with another instruction set checks the same rows through a checksum recorded
// here: FNV-1a (64 bits) of the sorted runs.csv rows of the small campaign, wall time
// aside. It was recorded on an AMD EPYC with AVX-512F (lanes = 8 flown by the AVX-512F
// unit) and must be reproduced by AVX2 machines (two AVX2 vectors) and by CPUs with
// neither (one lane). A change of the flown arithmetic changes it on purpose: record the
// new value, and say why in the commit.
BOOST_AUTO_TEST_CASE(rows_match_the_recorded_checksum_on_every_cpu) {
  const fs::path dir = scratch("checksum");
  const std::string rows = campaign_rows(small(dir, "\"auto\""), dir / "out", 2);
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a offset basis
  for (const unsigned char ch : rows) h = (h ^ ch) * 1099511628211ULL;  // FNV prime
  BOOST_TEST_MESSAGE("rows checksum: " << std::hex << h);
  BOOST_TEST(h == kRecordedRowsChecksum, "rows checksum " << std::hex << h << " != recorded " << kRecordedRowsChecksum);
}
