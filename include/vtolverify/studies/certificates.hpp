#pragma once
// The report's certificates (section 5c): certify.hpp's sandwich on every cell of the grid
// (gains (84), (86) x t_s = 1, 5, 10, 12.5 ms), DTQSMC with the consistent feed-forward and
// the paper's disturbance bounds, on the true plant. The falsifier runs a reduced protocol
// here (CertificatesOptions: one seeded trial of 200 simulations per channel, enough for the
// seeded search to reach the bang-bang optimum); `vtolverify certify` runs ARCH-COMP's
// 10 x 1500, and docs/benchmark.md reports it.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "vtolverify/model/scenario.hpp"
#include "vtolverify/studies/certify.hpp"

namespace vtol {

struct CertificatesOptions {
  bool enabled = true;
  int trials = 1;     // falsifier trials per channel
  int budget = 200;   // simulations per trial
};

struct CertificateCell {
  std::string gains;
  double ts = 0.0;   // s
  CertifyRun run;
};

// The slopes of the certificates figure: per gain set and channel, loglog_slope of the Euler
// band, the certified band, the witness and the nominal max|S| over the finished cells.
struct BandSlopes {
  std::string gains;
  int channel = 0;
  std::array<std::optional<double>, 4> slope{};  // Euler band, certified, witness, nominal
};

struct CertificatesData {
  CertificatesOptions options;
  std::vector<CertificateCell> cells;  // kGridGainSets x kGridSampleTimes, in that order
  std::vector<BandSlopes> slopes;      // per gain set (in cells' order) and channel
  std::size_t planned = 0;
  bool interrupted = false;
  double wall_s = 0.0;
};

/// The scenario of one cell: `base` with the gain preset, t_s, DTQSMC, consistent FF, hybrid.
Scenario certificate_scenario(const Scenario& base, const std::string& gains, double ts);
/// Runs every cell on `jobs` threads (cells in parallel); stops early on a stop request.
CertificatesData run_certificates(const Scenario& base, const CertificatesOptions& o, int jobs, bool progress);
/// Least-squares slope of log(y) against log(t_s) over the cells of `gains` whose values are
/// set; nullopt with fewer than two.
std::optional<double> loglog_slope(const std::vector<double>& ts, const std::vector<std::optional<double>>& y);

}  // namespace vtol
