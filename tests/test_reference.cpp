// Quintic minimum-jerk mission: endpoints, holds, and rates against finite differences.
#define BOOST_TEST_MODULE reference
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>

#include "vtolverify/model/reference.hpp"

using namespace vtol;

BOOST_AUTO_TEST_CASE(paper_mission_endpoints_and_holds) {
  const Mission m = Mission::paper();
  BOOST_TEST(m.at(0.0)[2].pos == 0.0);
  BOOST_TEST(m.at(10.0)[2].pos == 10.0);   // end of take-off segment: held value exactly
  BOOST_TEST(m.at(25.0)[2].pos == 10.0);
  BOOST_TEST(m.at(50.0)[2].pos == 0.0);
  BOOST_TEST(m.at(12.9)[0].pos == 0.0);
  BOOST_TEST(m.at(45.0)[0].pos == 5.0);
  // Mid-segment, s(1/2) = 1/2 by symmetry of the quintic.
  BOOST_TEST(std::abs(m.at(5.0)[2].pos - 5.0) <= 1e-14);
  BOOST_TEST(std::abs(m.at(26.5)[1].pos - 2.5) <= 1e-14);
  // Peak velocity of a quintic is 15/8 * distance / duration at the midpoint.
  BOOST_TEST(std::abs(m.at(5.0)[2].vel - 15.0 / 8.0 * 10.0 / 10.0) <= 1e-13);
  // Zero velocity and acceleration at the segment ends (continuity of the blend).
  const AxisSample start = m.at(40.0)[2];
  BOOST_TEST(start.vel == 0.0);
  BOOST_TEST(start.acc == 0.0);
}

BOOST_AUTO_TEST_CASE(rates_match_central_differences) {
  const Mission m = Mission::paper();
  const double h = 1e-5;
  double worst_v = 0.0, worst_a = 0.0;
  for (double t : {1.0, 3.3, 7.7, 14.0, 20.0, 33.3, 39.9, 42.0, 47.5}) {
    for (int a = 0; a < 3; ++a) {
      const double fd_v = (m.at(t + h)[a].pos - m.at(t - h)[a].pos) / (2 * h);
      const double fd_a = (m.at(t + h)[a].vel - m.at(t - h)[a].vel) / (2 * h);
      // Central-difference truncation h^2/6 |p'''| (< 1e-10 here) plus round-off
      // eps*|p|/h (~2e-10 for |p| <= 10 m): measured 6.4e-10 (velocity) and 2.0e-10
      // (acceleration); bounds 3e-9 and 1e-9.
      worst_v = std::max(worst_v, std::abs(fd_v - m.at(t)[a].vel));
      worst_a = std::max(worst_a, std::abs(fd_a - m.at(t)[a].acc));
      BOOST_TEST(std::abs(fd_v - m.at(t)[a].vel) <= 3e-9, "axis " << a << " t=" << t);
      BOOST_TEST(std::abs(fd_a - m.at(t)[a].acc) <= 1e-9, "axis " << a << " t=" << t);
    }
  }
  BOOST_TEST_MESSAGE("central differences: velocity " << worst_v << ", acceleration " << worst_a);
}
