// The radius maps the report's admissibility figures draw (analysis/linear/radius_maps.hpp) against
// closed forms, and the rendering room on a constructed ReportData: it writes what the data
// holds, and computes nothing of its own (milliseconds, no flight).
#define BOOST_TEST_MODULE rendering
#include <boost/test/unit_test.hpp>

#include "test_util.hpp"

#include <cmath>
#include <filesystem>
#include <string>

#include "vtolverify/analysis/linear/radius_maps.hpp"
#include "vtolverify/rendering/report.hpp"

using namespace vtol;
namespace fs = std::filesystem;

namespace {

// The Euler model's sliding loop in (e, e_dot) is [[1, t_s], [lambda (c - 1), c - t_s lambda]]
// with c = k1 - t_s k2 (admissibility.hpp); its characteristic polynomial factors as
// (z - c)(z - (1 - t_s lambda)), so rho = max(|c|, |1 - t_s lambda|).
double euler_rho(double k1, double k2, double lambda, double ts) {
  return std::max(std::abs(k1 - ts * k2), std::abs(1.0 - ts * lambda));
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_euler_sweep_is_the_closed_form) {
  const Gains g = Gains::paper84();
  const RadiusSweep r = radius_sweep(g.k1[kChPhi], g.k2[kChPhi], g.lambda[kChPhi], 2e-4, 100);
  BOOST_TEST_REQUIRE(r.ts.size() == 100u);
  for (std::size_t i = 0; i < r.ts.size(); ++i) {
    BOOST_TEST(r.ts[i] == 2e-4 * static_cast<double>(i + 1));
    // A 2x2 eigenvalue solve of a matrix with entries of order 1: 1e-12 is 1e4 ulp.
    BOOST_TEST(std::abs(r.euler[i] - euler_rho(g.k1[kChPhi], g.k2[kChPhi], g.lambda[kChPhi], r.ts[i])) < 1e-12);
    BOOST_TEST(r.zoh[i] >= 0.0);
  }
}

// rho = 1 on the Euler model where |k1 - t_s k2| = 1 (|1 - t_s lambda| < 1 here), so its
// boundary is the two lines k1 = t_s k2 +- 1, each crossed once per k2 row inside the box.
BOOST_AUTO_TEST_CASE(the_euler_boundary_is_the_two_lines) {
  const double lambda = 2.0, ts = 0.005;
  const GainRectangle area{-1.2, 1.2, 20.0, 240, 20};
  const auto b = radius_boundary(lambda, ts, LoopModel::euler, area);
  std::size_t expected = 0;
  for (int j = 0; j <= area.k2_steps; ++j) {
    const double k2 = area.k2_max * j / area.k2_steps;
    for (double k1 : {ts * k2 - 1.0, ts * k2 + 1.0}) expected += k1 > area.k1_min && k1 < area.k1_max;
  }
  BOOST_TEST(b.size() == expected);
  for (const auto& [k1, k2] : b) {
    // 50 halvings of a 0.01-wide bracket: 1e-17 below the rounding of k1 itself.
    BOOST_TEST(std::min(std::abs(k1 - (ts * k2 - 1.0)), std::abs(k1 - (ts * k2 + 1.0))) < 1e-12);
  }
}

// The ZOH boundary has no closed form here; each point must lie where rho crosses 1.
BOOST_AUTO_TEST_CASE(the_zoh_boundary_straddles_radius_one) {
  const double lambda = 2.0, ts = 0.005;
  const GainRectangle area{-1.2, 1.2, 20.0, 240, 10};
  const auto b = radius_boundary(lambda, ts, LoopModel::zoh, area);
  BOOST_TEST_REQUIRE(!b.empty());
  for (const auto& [k1, k2] : b) {
    const double lo = spectral_radius(zoh_closed_loop(k1 - 1e-7, k2, lambda, ts));
    const double hi = spectral_radius(zoh_closed_loop(k1 + 1e-7, k2, lambda, ts));
    BOOST_TEST(((lo < 1.0) != (hi < 1.0)));
  }
}

// A constructed ReportData, no flight: the conditions summary shows the failures the data
// lists, and the admissibility figure's rows are the data's sweep, value for value.
BOOST_AUTO_TEST_CASE(rendering_writes_what_the_data_holds) {
  ReportData d;
  Condition c{"phi", "zoh_spectral_radius", "sampled-data", "<", 1.25, 1.0, -0.25, false, "constructed"};
  d.conditions.push_back({RunKey{"paper84", 0.005}, {c}});
  d.counted_failures.push_back({std::vector<std::string>{"phi.constructed_euler"}, std::vector<std::string>{"phi.zoh_spectral_radius"}});
  for (auto& per_gains : d.radii.sweeps) {
    for (RadiusSweep& s : per_gains) s = RadiusSweep{{0.001, 0.002}, {0.5, 0.75}, {0.25, 1.5}};
  }
  d.sundials = "constructed";
  d.robustness.options.enabled = false;
  d.certificates.options.enabled = false;
  d.repair.options.enabled = false;
  const fs::path dir = vtol::test::scratch_dir("rendering", "constructed", true);
  write_report(d, {}, dir, {});
  const std::string summary = vtol::test::slurp(dir / "conditions_summary.csv");
  BOOST_TEST(summary.find("phi.constructed_euler") != std::string::npos);
  BOOST_TEST(summary.find("phi.zoh_spectral_radius") != std::string::npos);
  BOOST_TEST(vtol::test::slurp(dir / "report.json").find("\"sundials\": \"constructed\"") != std::string::npos);
  bool found = false;
  for (const Figure& f : report_figures(d)) {
    if (f.name != "admissibility_paper84") continue;
    found = true;
    BOOST_TEST_REQUIRE(f.blocks.size() == 4u);
    BOOST_TEST_REQUIRE(f.blocks[1].rows.size() == 2u);
    BOOST_TEST(f.blocks[1].rows[1][0] == 0.002);
    BOOST_TEST(f.blocks[1].rows[1][1] == 0.75);
    BOOST_TEST(f.blocks[1].rows[1][2] == 1.5);
  }
  BOOST_TEST(found);
}
