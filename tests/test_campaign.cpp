// Campaigns: determinism across thread counts, resumption after a kill, the row format,
// the aggregates, and bad campaign files.
#define BOOST_TEST_MODULE campaign
#include <boost/test/unit_test.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "vtolverify/analysis/linear/admissibility.hpp"
#include "test_util.hpp"
#include "vtolverify/campaign/campaign.hpp"
#include "vtolverify/sim/simulator.hpp"

using namespace vtol;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) { return vtol::test::scratch_dir("campaign", name, false); }

fs::path write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

// Short flights with every random effect on, so that determinism has something to prove.
const char* kSmall = R"(
[campaign]
name = "test"
seed = 11
samples = 3
[axes]
t_s = [0.002, 0.005]
disturbance = ["random", "worst", "z=constant;phi=random;theta=paper;psi=none"]
mismatch = [0.1]
jitter = [0.1]
drop_probability = [0.05]
noise_scale = [1.0]
[sensor]
noise_position = 1e-4
noise_attitude = 1e-5
quantum_rate = 1e-6
[mismatch]
mode = "random"
)";

std::string comparable(const RunRow& r) {
  RunRow x = r;
  x.wall_s = 0.0;
  const std::string s = format_run_row(x);
  return s.substr(0, s.rfind(','));
}

std::vector<std::string> sorted_rows(const fs::path& dir) {
  std::vector<RunRow> rows = read_runs(dir / "runs.csv");
  std::sort(rows.begin(), rows.end(), [](const RunRow& a, const RunRow& b) { return a.run < b.run; });
  std::vector<std::string> out;
  for (const RunRow& r : rows) out.push_back(comparable(r));
  return out;
}

Campaign small_campaign(const fs::path& dir, double T = 3.0) {
  const fs::path scen = write(dir / "in" / "base.toml", "[simulation]\nT = " + std::to_string(T) + "\n");
  std::string text = kSmall;
  text.insert(text.find("samples"), "scenario = \"base.toml\"\n");
  return load_campaign(write(dir / "in" / "campaign.toml", text).string());
}

}  // namespace

BOOST_AUTO_TEST_CASE(rows_do_not_depend_on_thread_count_or_order) {
  const fs::path root = scratch("threads");
  const Campaign c = small_campaign(root);
  BOOST_TEST_REQUIRE(c.run_count() == 2 * 3 * 3);
  CampaignOptions one, two;
  one.jobs = 1;
  two.jobs = 2;
  one.progress = two.progress = false;
  one.figures = two.figures = false;
  const CampaignOutcome o1 = run_campaign(c, root / "one", one);
  const CampaignOutcome o2 = run_campaign(c, root / "two", two);
  BOOST_TEST(o1.complete);
  BOOST_TEST(o2.complete);
  const auto a = sorted_rows(root / "one"), b = sorted_rows(root / "two");
  BOOST_TEST_REQUIRE(a.size() == 18u);
  BOOST_TEST(a == b);
  // A run computed alone, out of order, gives the same row.
  BOOST_TEST(comparable(execute_run(c, 13)) == a[13]);
  // The random effects are live: the three samples of a random cell differ.
  const auto r0 = read_runs(root / "one" / "runs.csv");
  std::set<double> errs;
  for (const RunRow& r : r0) {
    if (r.cell == 0) errs.insert(r.max_position_error_m);
  }
  BOOST_TEST(errs.size() == 3u);
}

BOOST_AUTO_TEST_CASE(a_killed_campaign_resumes_and_ignores_a_torn_row) {
  const fs::path root = scratch("resume");
  const Campaign c = small_campaign(root, 1.0);
  CampaignOptions opts;
  opts.progress = false;
  opts.figures = false;
  opts.jobs = 2;
  opts.stop_after = 5;  // as if killed after five rows
  const CampaignOutcome first = run_campaign(c, root / "out", opts);
  BOOST_TEST(!first.complete);
  BOOST_TEST(first.ran == 5);
  BOOST_TEST(!fs::exists(root / "out" / "cells.csv"));
  const auto before = sorted_rows(root / "out");
  BOOST_TEST_REQUIRE(before.size() == 5u);
  // A kill mid-write: half a row with no newline; and a row whose bytes were damaged.
  {
    std::string good;
    std::ifstream in(root / "out" / "runs.csv");
    std::getline(in, good);  // header
    std::getline(in, good);  // a complete row
    std::string damaged = good;
    damaged[damaged.find(",ok,") + 1] = 'k';
    std::ofstream out(root / "out" / "runs.csv", std::ios::app);
    out << damaged << "\n" << good.substr(0, good.size() / 2);
  }
  opts.stop_after = -1;
  const CampaignOutcome second = run_campaign(c, root / "out", opts);
  BOOST_TEST(second.complete);
  BOOST_TEST(second.skipped == 5);
  BOOST_TEST(second.ran == c.run_count() - 5);
  const auto after = sorted_rows(root / "out");
  BOOST_TEST_REQUIRE(after.size() == static_cast<std::size_t>(c.run_count()));
  std::set<long> runs;
  for (const RunRow& r : read_runs(root / "out" / "runs.csv")) runs.insert(r.run);
  BOOST_TEST(runs.size() == static_cast<std::size_t>(c.run_count()));  // each once
  for (const std::string& row : before) BOOST_TEST(std::count(after.begin(), after.end(), row) == 1);
  // The same rows as an uninterrupted campaign.
  opts.jobs = 1;
  run_campaign(c, root / "fresh", opts);
  BOOST_TEST(after == sorted_rows(root / "fresh"));
  BOOST_TEST(fs::exists(root / "out" / "cells.csv"));
}

BOOST_AUTO_TEST_CASE(a_directory_of_another_campaign_is_refused) {
  const fs::path root = scratch("other");
  const Campaign c = small_campaign(root, 0.5);
  CampaignOptions opts;
  opts.progress = false;
  opts.figures = false;
  run_campaign(c, root / "out", opts);
  std::string text = kSmall;
  text.replace(text.find("seed = 11"), 9, "seed = 12");
  const Campaign other = load_campaign(write(root / "in" / "other.toml", text).string());
  BOOST_CHECK_THROW(run_campaign(other, root / "out", opts), CampaignError);
  // The directory's own campaign reloads and matches.
  BOOST_TEST(load_campaign_dir(root / "out").fingerprint == c.fingerprint);
}

BOOST_AUTO_TEST_CASE(rows_round_trip_and_reject_damage) {
  const fs::path root = scratch("rows");
  const Campaign c = small_campaign(root, 0.5);
  const RunRow r = execute_run(c, 4);
  const std::string line = format_run_row(r);
  const auto back = parse_run_row(line);
  BOOST_TEST_REQUIRE(back.has_value());
  BOOST_TEST(format_run_row(*back) == line);
  BOOST_TEST(!parse_run_row(line.substr(0, line.size() - 1)).has_value());
  std::string tampered = line;
  tampered[tampered.find(',') - 1] = '9';  // the run index
  BOOST_TEST(!parse_run_row(tampered).has_value());
  BOOST_TEST(!parse_run_row("").has_value());
  BOOST_TEST(line.find("nan") == std::string::npos);
  BOOST_TEST(line.find("inf") == std::string::npos);
}

// Wilson 95 % interval by hand: k = 5, n = 10, z = 1.96: centre 0.5, half-width
// 1.96 sqrt(0.025 + 0.009604) / 1.38416 = 0.26341. k = 0, n = 4: [0, 0.4899].
BOOST_AUTO_TEST_CASE(wilson_interval_matches_hand_calculation) {
  auto [lo, hi] = wilson_interval(5, 10);
  BOOST_TEST(std::abs(lo - 0.23659) < 1e-4);
  BOOST_TEST(std::abs(hi - 0.76341) < 1e-4);
  std::tie(lo, hi) = wilson_interval(0, 4);
  BOOST_TEST(lo == 0.0);
  BOOST_TEST(std::abs(hi - 3.8416 / 7.8416) < 1e-4);  // z^2 / (n + z^2)
  // An asymmetric case, k = 3, n = 20 (p = 0.15), z = 1.959964 (z^2 = 3.841459):
  //   centre = (0.15 + 3.841459 / 40) / (1 + 3.841459 / 20) = 0.2460365 / 1.1920729 = 0.2063938
  //   half   = z sqrt(0.15 * 0.85 / 20 + 3.841459 / 1600) / 1.1920729
  //          = 1.959964 * sqrt(0.006375 + 0.0024009) / 1.1920729 = 0.1540251
  // so [0.0523687, 0.3604189]. The hand values carry 7 digits: bound 2e-7.
  std::tie(lo, hi) = wilson_interval(3, 20);
  BOOST_TEST(std::abs(lo - 0.0523687) < 2e-7, lo);
  BOOST_TEST(std::abs(hi - 0.3604189) < 2e-7, hi);
}

BOOST_AUTO_TEST_CASE(aggregates_count_what_the_rows_say) {
  const fs::path root = scratch("agg");
  const Campaign c = small_campaign(root, 0.5);
  std::vector<RunRow> rows;
  for (long r = 0; r < c.run_count(); ++r) rows.push_back(execute_run(c, r));
  rows[0].success = false;
  rows[0].status = "nonfinite";
  const auto cells = aggregate(c, rows);
  BOOST_TEST_REQUIRE(cells.size() == static_cast<std::size_t>(c.cell_count()));
  BOOST_TEST(cells[0].runs == 3);
  BOOST_TEST(cells[0].completed == 2);
  BOOST_TEST(cells[0].worst_run == 0);  // a failure is the worst case
  BOOST_TEST(cells[0].worst_seed == rows[0].seed);
  long succ = 0;
  for (int i = 0; i < 3; ++i) succ += rows[i].success;
  BOOST_TEST(cells[0].successes == succ);
}

BOOST_AUTO_TEST_CASE(model_mismatch_corners_are_exact) {
  const fs::path root = scratch("corners");
  std::string text = kSmall;
  text.replace(text.find("mode = \"random\""), 15, "mode = \"corners\"");
  const Campaign c = load_campaign(write(root / "c.toml", text).string());
  const Scenario nominal = c.base;
  for (long sample = 0; sample < 3; ++sample) {
    const Scenario s = run_scenario(c, sample);
    BOOST_TEST_REQUIRE(s.controller_model.has_value());
    BOOST_TEST(s.controller_model->m == nominal.plant.m);
    const double want_m = nominal.plant.m * (1.0 + ((sample & 1) ? 0.1 : -0.1));
    BOOST_TEST(s.plant.m == want_m);
    const double want_ix = nominal.plant.I_x * (1.0 + ((sample >> 1 & 1) ? 0.1 : -0.1));
    BOOST_TEST(s.plant.I_x == want_ix);
  }
}

BOOST_AUTO_TEST_CASE(bad_campaign_files_name_the_problem) {
  const fs::path root = scratch("bad");
  auto expect = [&](const std::string& text, const std::string& needle) {
    const fs::path p = write(root / "bad.toml", text);
    try {
      load_campaign(p.string());
      BOOST_ERROR("accepted: " << text);
    } catch (const CampaignError& e) {
      BOOST_TEST(std::string(e.what()).find(needle) != std::string::npos, "message: " << e.what() << " wanted: " << needle);
    }
  };
  expect("", "is empty");
  expect("[campaign]\nsamples = 0\n", "campaign.samples");
  expect("[campaign]\nsampels = 2\n", "unknown key 'campaign.sampels'");
  expect("[axes]\nt_s = \"fast\"\n", "axes.t_s");
  expect("[axes]\ngains = [\"paper99\"]\n", "axes.gains");
  expect("[axes]\ndisturbance = [\"z=storm\"]\n", "axes.disturbance");
  expect("[axes]\nt_s = [0.001, 0.001]\n", "repeats a value");
  expect("[axes]\nt_s = [-0.001]\n", "simulation.t_s");
  expect("[axes]\nplant = [\"euler\"]\ndelay = [0.5]\n", "timing.delay");
  expect("[axes]\nt_s = {from = 0.001, to = 0.01}\n", "axes.t_s.count");
  expect("[axes]\ngain_scale = {from = 1, to = 2, count = 100000}\nt_s = {from = 0.001, to = 0.01, count = 1000}\n",
         "exceed the limit");
  expect("[campaign\n", "not valid TOML");
  expect("[disturbance]\nbound = [0.1, 0.1]\n", "disturbance.bound");
  expect("[axes]\nmismatch = [0.1, 1.2]\n", "axes.mismatch");  // a negative mass could be drawn
  BOOST_CHECK_THROW(load_campaign((root / "missing.toml").string()), CampaignError);
}

// The cells' statistics from constructed rows of cell 1 (runs 3, 4, 5), by hand:
//   average fitness 90, 80, 95 -> sorted 80, 90, 95; type-7 percentiles at q (n - 1) = 2q:
//     p05 = 80 + 0.1 (90 - 80) = 81, p50 = 90, p95 = 90 + 0.9 (95 - 90) = 94.5
//   max position error 0.1, 0.3, 0.2 m -> p50 0.2, p95 0.2 + 0.9 * 0.1 = 0.29, max 0.3
//   band held in runs 3 and 5: rate 2/3; success only in run 5: rate 1/3
BOOST_AUTO_TEST_CASE(cell_percentiles_and_rates_by_hand) {
  const fs::path root = scratch("cellstats");
  const Campaign c = small_campaign(root, 0.5);
  std::vector<RunRow> rows;
  const double fit[] = {90, 80, 95}, err[] = {0.1, 0.3, 0.2};
  const bool holds[] = {true, false, true}, success[] = {false, false, true};
  for (int i = 0; i < 3; ++i) {
    RunRow r;
    r.run = 3 + i;
    r.cell = 1;
    r.sample = i;
    r.status = "ok";
    r.fitness[5] = fit[i];
    r.max_position_error_m = err[i];
    r.band_holds = holds[i];
    r.success = success[i];
    rows.push_back(r);
  }
  const auto cells = aggregate(c, rows);
  BOOST_TEST_REQUIRE(cells.size() == static_cast<std::size_t>(c.cell_count()));
  const CellStats& st = cells[1];
  BOOST_TEST(st.runs == 3);
  BOOST_TEST(st.completed == 3);
  BOOST_TEST(st.successes == 1);
  // Interpolations of values <= 95: a few ulps (1.4e-14 each); bound 1e-13.
  const double tol = 1e-13;
  BOOST_TEST_REQUIRE(st.fitness_p05.has_value());
  BOOST_TEST(std::abs(*st.fitness_p05 - 81.0) <= tol, *st.fitness_p05);
  BOOST_TEST(std::abs(*st.fitness_p50 - 90.0) <= tol);
  BOOST_TEST(std::abs(*st.fitness_p95 - 94.5) <= tol, *st.fitness_p95);
  BOOST_TEST_REQUIRE(st.error_p95.has_value());
  BOOST_TEST(std::abs(*st.error_p50 - 0.2) <= 1e-16);
  BOOST_TEST(std::abs(*st.error_p95 - 0.29) <= 1e-16, *st.error_p95);
  BOOST_TEST(*st.error_max == 0.3);
  BOOST_TEST_REQUIRE(st.band_hold_rate.has_value());
  BOOST_TEST(*st.band_hold_rate == 2.0 / 3.0);
  BOOST_TEST(*st.success_rate == 1.0 / 3.0);
  BOOST_TEST(st.worst_run == 4);  // the largest error among completed runs
  BOOST_TEST(!cells[0].success_rate.has_value());  // a cell without rows has no rates
}

// noise_scale multiplies each [sensor] noise standard deviation; the quanta are unscaled.
BOOST_AUTO_TEST_CASE(noise_scale_multiplies_the_sensor_noise) {
  const fs::path root = scratch("noisescale");
  std::string text = kSmall;
  text.replace(text.find("noise_scale = [1.0]"), 19, "noise_scale = [0.0, 2.5]");
  const Campaign c = load_campaign(write(root / "c.toml", text).string());
  BOOST_TEST_REQUIRE(c.cell_count() == 12);
  long scaled = 0;
  for (long run = 0; run < c.run_count(); ++run) {
    const Scenario s = run_scenario(c, run);
    const auto ix = c.coords(run / c.samples);
    const std::string& label = c.axes[11].labels[ix[11]];
    // 2.5 x (1e-4, 1e-5, 0, 0): a product, one rounding (relative 1.1e-16); bound 2e-16.
    const double f = label == "0" ? 0.0 : 2.5;
    const double want[4] = {f * 1e-4, f * 1e-5, 0.0, 0.0};
    if (f > 0) ++scaled;
    for (int g = 0; g < 4; ++g) {
      BOOST_TEST(std::abs(s.sensor.noise_std[g] - want[g]) <= 2e-16 * want[g], "run " << run << " label " << label);
    }
    BOOST_TEST(s.sensor.quantum[3] == 1e-6);
  }
  BOOST_TEST(scaled == c.run_count() / 2);
}

// The success rule (README): a run succeeds when it completed, its largest position error is
// within success.max_position_error, every channel held its band (require_band) and no torque
// put more than success.max_torque_nyquist_share of its power near Nyquist. Checked on every
// row from the row's own columns, with thresholds at which each clause alone decides some
// row (1 s flights: errors 2e-7 .. 3e-4 m, shares 0.03 .. 0.9997; the Euler cells' shares
// are the lane path's online estimate).
BOOST_AUTO_TEST_CASE(success_rule_combines_its_criteria) {
  const fs::path root = scratch("success");
  write(root / "base.toml", "[simulation]\nT = 1.0\n");
  const Campaign c = load_campaign(write(root / "campaign.toml", R"(
[campaign]
name = "success"
scenario = "base.toml"
seed = 3
samples = 1
[axes]
t_s = [0.001, 0.005]
plant = ["euler", "hybrid"]
feedforward = ["consistent"]
disturbance = ["paper", "worst"]
mismatch = [0.0, 0.3]
[mismatch]
mode = "corners"
[success]
max_position_error = 1e-5
require_band = true
max_torque_nyquist_share = 0.9995
)").string());
  long decided_by_band = 0, decided_by_error = 0, decided_by_share = 0, successes = 0;
  for (long run = 0; run < c.run_count(); ++run) {
    const RunRow r = execute_run(c, run);
    const bool ok = r.status == "ok", err = r.max_position_error_m <= 1e-5, share = r.torque_nyquist_share <= 0.9995;
    BOOST_TEST(r.success == (ok && err && r.band_holds && share), "run " << run);
    decided_by_band += ok && err && share && !r.band_holds;
    decided_by_error += ok && !err && share && r.band_holds;
    decided_by_share += ok && err && !share && r.band_holds;
    successes += r.success;
  }
  BOOST_TEST_MESSAGE("success rule: " << successes << " successes; decided by band " << decided_by_band
                     << ", error " << decided_by_error << ", share " << decided_by_share);
  BOOST_TEST(successes > 0);
  BOOST_TEST(decided_by_band > 0);
  BOOST_TEST(decided_by_error > 0);
  BOOST_TEST(decided_by_share > 0);
}

namespace {

using vtol::test::read_csv;

// The type-7 percentile (linear interpolation between order statistics), written here.
double type7(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double h = (static_cast<double>(v.size()) - 1.0) * q;
  const auto j = static_cast<std::size_t>(h);
  return j + 1 < v.size() ? v[j] + (h - static_cast<double>(j)) * (v[j + 1] - v[j]) : v[j];
}

}  // namespace

// cells.csv against a computation from runs.csv by the test: each cell's fitness and error
// percentiles, band-hold and success rates. Euler cells hold their bands (the reaching law
// is exact there), hybrid ones at 5 ms do not; the error threshold lies between the cells'
// errors (Euler 5.30e-3 m, hybrid 5.24e-3 m) so that success and band-hold differ in every run.
BOOST_AUTO_TEST_CASE(cells_csv_matches_a_computation_from_runs_csv) {
  const fs::path root = scratch("cellscsv");
  // x and y move from the start, so that every fitness of the average is defined in 1 s.
  write(root / "base.toml", "[simulation]\nT = 1.0\n[[mission.x]]\nt_start = 0.0\nt_end = 1.0\nto = 0.01\n"
                            "[[mission.y]]\nt_start = 0.0\nt_end = 1.0\nto = -0.01\n");
  const Campaign c = load_campaign(write(root / "campaign.toml", R"(
[campaign]
name = "cells"
scenario = "base.toml"
seed = 5
samples = 5
[axes]
t_s = [0.005]
plant = ["euler", "hybrid"]
feedforward = ["consistent"]
disturbance = ["random"]
[success]
max_position_error = 5.27e-3
)").string());
  CampaignOptions opts;
  opts.progress = false;
  opts.figures = false;
  opts.jobs = 1;
  BOOST_TEST_REQUIRE(run_campaign(c, root / "out", opts).complete);
  const auto runs = read_csv(root / "out" / "runs.csv"), cells = read_csv(root / "out" / "cells.csv");
  BOOST_TEST_REQUIRE(runs.size() == 10u);
  BOOST_TEST_REQUIRE(cells.size() == 2u);
  long holds_differ_from_success = 0;
  for (const auto& cell : cells) {
    std::vector<double> fit, err;
    double holds = 0, succ = 0, n = 0;
    for (const auto& r : runs) {
      if (r.at("cell") != cell.at("cell")) continue;
      fit.push_back(std::stod(r.at("fitness_average_pct")));
      err.push_back(std::stod(r.at("max_position_error_m")));
      holds += r.at("band_holds") == "1";
      succ += r.at("success") == "1";
      holds_differ_from_success += r.at("band_holds") != r.at("success");
      ++n;
    }
    BOOST_TEST_REQUIRE(n == 5.0);
    BOOST_TEST_MESSAGE("cell " << cell.at("cell") << ": band holds " << holds << ", successes " << succ);
    // Both sides read the shortest round-trip decimals; the test's interpolation may round
    // differently from the suite's by an ulp or two of values <= 100: relative 1e-15.
    auto near = [](const std::string& got, double want) {
      return std::abs(std::stod(got) - want) <= 1e-15 * std::max(1.0, std::abs(want));
    };
    BOOST_TEST(near(cell.at("fitness_avg_p05_pct"), type7(fit, 0.05)), cell.at("fitness_avg_p05_pct"));
    BOOST_TEST(near(cell.at("fitness_avg_p50_pct"), type7(fit, 0.50)));
    BOOST_TEST(near(cell.at("fitness_avg_p95_pct"), type7(fit, 0.95)));
    BOOST_TEST(near(cell.at("max_position_error_p50_m"), type7(err, 0.50)));
    BOOST_TEST(near(cell.at("max_position_error_p95_m"), type7(err, 0.95)));
    BOOST_TEST(near(cell.at("max_position_error_max_m"), *std::max_element(err.begin(), err.end())));
    BOOST_TEST(std::stod(cell.at("band_hold_rate")) == holds / n);
    BOOST_TEST(std::stod(cell.at("success_rate")) == succ / n);
  }
  BOOST_TEST(holds_differ_from_success > 0);
}

// The design_model axis (errata E28): each cell flies the law of its design, and its ZOH
// radius is that design's, here against the closed form of the zoh design's eigenvalues,
// max(|k1 - t_s k2|, (2 - t_s lambda) / (2 + t_s lambda)), written from the derivation.
// (84) at 5 ms: the Euler design's radius exceeds 1 (1.03 for phi), the zoh design's is 0.78
// (the surface mode of z, lambda = 50).
BOOST_AUTO_TEST_CASE(design_model_axis_sets_the_law_and_its_radius) {
  const fs::path root = scratch("design");
  const std::string text = "[campaign]\nname = \"design\"\nseed = 1\nsamples = 1\n"
                           "[axes]\nt_s = [0.005]\ndesign_model = [\"euler\", \"zoh\"]\n";
  const Campaign c = load_campaign(write(root / "c.toml", text).string());
  const auto cells = aggregate(c, {});
  BOOST_REQUIRE_EQUAL(cells.size(), 2u);
  const Gains G = Gains::paper84();
  for (const CellStats& st : cells) {
    const Scenario s = run_scenario(c, st.cell * c.samples);
    BOOST_REQUIRE(st.zoh_radius_max.has_value());
    if (s.controller.design_model == DesignModel::euler) {
      BOOST_TEST(st.axis[12] == "euler");
      BOOST_TEST(*st.zoh_radius_max > 1.02);
      continue;
    }
    BOOST_TEST(st.axis[12] == "zoh");
    double closed = 0.0;
    for (int ch = 0; ch < kChannelCount; ++ch) {
      const double u = 0.005 * G.lambda[ch];
      closed = std::max({closed, std::abs(G.k1[ch] - 0.005 * G.k2[ch]), (2.0 - u) / (2.0 + u)});
    }
    // Eigenvalues of a 2x2 with entries of order 1..lambda: 1e-12 (as test_zoh_design.cpp).
    BOOST_TEST(std::abs(*st.zoh_radius_max - closed) <= 1e-12);
  }
  BOOST_CHECK_THROW(load_campaign(write(root / "bad.toml", "[axes]\ndesign_model = [\"tustin\"]\n").string()),
                    CampaignError);
}

// The ZOH radius of a cell is that of the loop it flies: a delay adds the held input, the
// backward-difference velocity error the previous error (admissibility.hpp:
// zoh_closed_loop_flown, tested against a simulated loop in test_admissibility.cpp);
// jittered cells have no fixed map and say so, with no number. Without delay and with the
// measured velocity the radius is the 2x2 ZOH radius of check-gains.
BOOST_AUTO_TEST_CASE(cell_radius_is_that_of_the_loop_flown) {
  const fs::path root = scratch("radius");
  for (const char* ve : {"measured", "backward-difference"}) {
    const fs::path scen = write(root / ve / "base.toml", std::string("[controller]\nvelocity_error = \"") + ve + "\"\n");
    const std::string text = "[campaign]\nname = \"radius\"\nseed = 1\nsamples = 1\nscenario = \"base.toml\"\n"
                             "[axes]\nt_s = [0.002]\ndelay = [0.0, 0.5]\njitter = [0.0, 0.1]\n";
    const Campaign c = load_campaign(write(root / ve / "c.toml", text).string());
    const auto cells = aggregate(c, {});
    BOOST_REQUIRE_EQUAL(cells.size(), 4u);
    const bool bd = std::string(ve) == "backward-difference";
    const Gains G = Gains::paper84();
    for (const CellStats& st : cells) {
      const Scenario s = run_scenario(c, st.cell * c.samples);
      BOOST_TEST_CONTEXT(ve << " delay " << s.timing.delay << " jitter " << s.timing.jitter) {
        if (s.timing.jitter > 0.0) {
          BOOST_TEST(!st.zoh_radius_max.has_value());
          BOOST_TEST(st.zoh_radius_status == "not applicable: jitter makes the sampling instants random");
          continue;
        }
        BOOST_REQUIRE(st.zoh_radius_max.has_value());
        BOOST_TEST(st.zoh_radius_status.empty());
        double flown = 0.0, plain = 0.0;
        for (int ch = 0; ch < kChannelCount; ++ch) {
          flown = std::max(flown, spectral_radius(zoh_closed_loop_flown(G.k1[ch], G.k2[ch], G.lambda[ch], 0.002,
                                                                        s.timing.delay, bd)));
          plain = std::max(plain, spectral_radius(zoh_closed_loop(G.k1[ch], G.k2[ch], G.lambda[ch], 0.002)));
        }
        BOOST_TEST(*st.zoh_radius_max == flown);
        if (s.timing.delay == 0.0 && !bd) BOOST_TEST(std::abs(*st.zoh_radius_max - plain) < 1e-14);
        // A half-sample delay or a backward difference moves the radius by more than 1e-3.
        if (s.timing.delay > 0.0 || bd) BOOST_TEST(std::abs(*st.zoh_radius_max - plain) > 1e-3);
      }
    }
  }
}

// A cell's gains_admissible is check-gains' verdict: (84) and (86) at 1, 5 and 10 ms, the
// column against the executable's exit status (0 all counted conditions hold, 1 not) and
// both against the edges of the ZOH model (admissibility.hpp, test_admissibility.cpp): phi's
// ZOH radius reaches 1 at 4.76 ms for (84) and 14.3 ms for (86), so (84) is admissible at
// 1 ms only and (86) at all three.
BOOST_AUTO_TEST_CASE(gains_admissible_agrees_with_check_gains_exit_status) {
  const fs::path root = scratch("agree");
  const std::string text = "[campaign]\nname = \"agree\"\nseed = 1\nsamples = 1\n"
                           "[axes]\nt_s = [0.001, 0.005, 0.01]\ngains = [\"paper84\", \"paper86\"]\n";
  const Campaign c = load_campaign(write(root / "c.toml", text).string());
  const auto cells = aggregate(c, {});
  BOOST_REQUIRE_EQUAL(cells.size(), 6u);
  const std::map<std::pair<std::string, double>, bool> expected = {
      {{"paper84", 0.001}, true},  {{"paper84", 0.005}, false}, {{"paper84", 0.01}, false},
      {{"paper86", 0.001}, true},  {{"paper86", 0.005}, true},  {{"paper86", 0.01}, true}};
  for (const CellStats& st : cells) {
    const Scenario s = run_scenario(c, st.cell * c.samples);
    BOOST_TEST_CONTEXT(s.gains_preset << " at " << s.sim.t_s) {
      const std::string cmd = std::string(VTOLVERIFY_EXE) + " check-gains --gains " + s.gains_preset +
                              " --ts " + std::to_string(s.sim.t_s) + " > /dev/null 2>&1";
      const int raw = std::system(cmd.c_str());
      BOOST_REQUIRE(WIFEXITED(raw));
      const int status = WEXITSTATUS(raw);
      BOOST_TEST((status == 0 || status == 1), status);
      BOOST_TEST(st.gains_admissible == (status == 0));
      BOOST_TEST(st.gains_admissible == expected.at({s.gains_preset, s.sim.t_s}));
    }
  }
}

// The physical axes, two paths to one answer: a campaign run with the true mass x 1.2 flies
// exactly (sample for sample) the scenario --set plant.m=3.6 --set controller_model.m=3
// gives, the controller keeping the nominal 3 kg (Table 1); and bound_scale doubles every
// channel's amplitude. A flight with the controller told the new mass differs (so the
// pinned model is what the campaign flies), as does the nominal one (so the factor acts).
BOOST_AUTO_TEST_CASE(physical_axes_fly_what_set_flies) {
  const fs::path root = scratch("physical");
  write(root / "s.toml", "[simulation]\nT = 2\nt_s = 0.005\n");
  const std::string text = "[campaign]\nname = \"phys\"\nscenario = \"s.toml\"\nintegrator = \"cvode\"\n"
                           "reference_check = false\n[axes]\nm_scale = [1.0, 1.2]\nI_y_scale = [0.9]\nbound_scale = [2.0]\n";
  const Campaign c = load_campaign(write(root / "c.toml", text).string());
  BOOST_REQUIRE_EQUAL(c.cell_count(), 2);
  const Scenario heavy = run_scenario(c, 1);
  const PlantParams nominal;  // Table 1: m = 3 kg, I_y = 3.0671 kg m^2
  BOOST_TEST(std::abs(heavy.plant.m - 3.6) <= 1e-15 * 3.6);  // one rounding of 3 x 1.2
  BOOST_TEST(std::abs(heavy.plant.I_y - 0.9 * nominal.I_y) <= 1e-15 * nominal.I_y);
  BOOST_TEST(heavy.plant.I_x == nominal.I_x);
  BOOST_TEST(heavy.model().m == nominal.m);
  BOOST_TEST(heavy.model().I_y == nominal.I_y);
  const DistVec d0 = Disturbance::paper().bounds(), d = heavy.disturbance.bounds();
  for (int ch = 0; ch < kChannelCount; ++ch) BOOST_TEST(d[ch] == 2.0 * d0[ch]);

  char m_text[64], iy_text[64], iy0_text[64];
  std::snprintf(m_text, sizeof m_text, "plant.m=%.17g", heavy.plant.m);
  std::snprintf(iy_text, sizeof iy_text, "plant.I_y=%.17g", heavy.plant.I_y);
  std::snprintf(iy0_text, sizeof iy0_text, "controller_model.I_y=%.17g", nominal.I_y);
  KeyOrigins o;
  Scenario set = load_scenario((root / "s.toml").string(), Scenario{}, o);
  for (const std::string& kv : {std::string(m_text), std::string(iy_text), std::string("controller_model.m=3"),
                               std::string(iy0_text), std::string("disturbance.z.amplitude=0.2"),
                               std::string("disturbance.phi.amplitude=0.2"), std::string("disturbance.theta.amplitude=0.24"),
                               std::string("disturbance.psi.amplitude=0.12")}) {
    set = apply_scenario_setting(kv, set, o);
  }
  validate(set, o);
  set.seed = heavy.seed;
  set.sim.integrator = heavy.sim.integrator;
  const Trajectory a = simulate(heavy), b = simulate(set);
  BOOST_REQUIRE_EQUAL(a.samples.size(), b.samples.size());
  BOOST_REQUIRE(a.samples.size() == 400u);
  double diff = 0.0;
  for (std::size_t k = 0; k < a.samples.size(); ++k) diff = std::max(diff, (a.samples[k].X - b.samples[k].X).cwiseAbs().maxCoeff());
  BOOST_TEST(diff == 0.0);  // the same scenario, the same arithmetic

  Scenario told = heavy;  // the controller told the true mass and inertia
  told.controller_model.reset();
  const Trajectory t = simulate(told), n = simulate(run_scenario(c, 0));
  double told_diff = 0.0, nominal_diff = 0.0;
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    told_diff = std::max(told_diff, (a.samples[k].X - t.samples[k].X).cwiseAbs().maxCoeff());
    nominal_diff = std::max(nominal_diff, (a.samples[k].X - n.samples[k].X).cwiseAbs().maxCoeff());
  }
  BOOST_TEST(told_diff > 1e-6);
  BOOST_TEST(nominal_diff > 1e-6);

  auto refused = [&](const std::string& axes, const std::string& message) {
    try {
      load_campaign(write(root / "bad.toml", "[axes]\n" + axes + "\n").string());
      BOOST_ERROR("accepted: " << axes);
    } catch (const CampaignError& e) {
      BOOST_TEST(std::string(e.what()) == "campaign file '" + (root / "bad.toml").string() + "': " + message);
    }
  };
  refused("I_z_scale = [1.0, 0.0]", "key 'axes.I_z_scale' must hold factors > 0 (" + (root / "bad.toml").string() +
                                        ":2), got 0: a mass or inertia must stay > 0");
  refused("bound_scale = [-1]", "key 'axes.bound_scale' must hold factors >= 0 (" + (root / "bad.toml").string() +
                                    ":2), got -1: a bound d is a magnitude");
}
