#include "vtolverify/analysis/measures/chattering.hpp"

#include <cmath>
#include <complex>
#include <numeric>
#include <vector>

#include <unsupported/Eigen/FFT>

#include "analysis/measures/online.hpp"

namespace vtol {

double high_frequency_power_share(const std::vector<double>& x, double fraction) {
  const std::size_t n = x.size();
  if (n < 4) return 0.0;
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(n);
  std::vector<double> centred(n);
  for (std::size_t i = 0; i < n; ++i) centred[i] = x[i] - mean;
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> spec;
  fft.fwd(spec, centred);
  // One-sided spectrum: bins 1 .. n/2 (bin j has frequency j / (n t_s); Nyquist is n/2).
  double total = 0.0, high = 0.0;
  const double nyquist_bin = static_cast<double>(n) / 2.0;
  for (std::size_t j = 1; j <= n / 2; ++j) {
    const double p = std::norm(spec[j]);
    total += p;
    if (static_cast<double>(j) >= fraction * nyquist_bin) high += p;
  }
  return total > 0.0 ? high / total : 0.0;
}

// Saturation and total variation from the campaign rows' accumulator (analysis/measures/online.hpp);
// sign flips, reversals and the FFT's power share (the reference for the rows' estimate) here.
std::array<ChatterResult, kInputDim> analyse_chattering(const Trajectory& traj, double t_s) {
  std::array<ChatterResult, kInputDim> out{};
  const std::size_t n = traj.samples.size();
  const FlightStats f = n == 0 ? FlightStats{} : analyse_stored(traj, FlightSetup{{}, t_s});
  for (int i = 0; i < kInputDim; ++i) {
    ChatterResult& r = out[i];
    r.input = i;
    if (n == 0) continue;
    r.saturation_fraction = f.input[i].saturation_fraction;
    r.total_variation_per_s = f.input[i].total_variation_per_s;
    std::vector<double> u(n);
    for (std::size_t k = 0; k < n; ++k) u[k] = traj.samples[k].ctrl.u_applied[i];
    std::size_t flips = 0, reversals = 0;
    for (std::size_t k = 1; k < n; ++k) {
      if (u[k] * u[k - 1] < 0.0) ++flips;
      if (k >= 2 && (u[k] - u[k - 1]) * (u[k - 1] - u[k - 2]) < 0.0) ++reversals;
    }
    if (n > 1) r.sign_flip_rate = static_cast<double>(flips) / static_cast<double>(n - 1);
    if (n > 2) r.increment_reversal_rate = static_cast<double>(reversals) / static_cast<double>(n - 2);
    r.nyquist_power_share = high_frequency_power_share(u, 0.8);
  }
  return out;
}

}  // namespace vtol
