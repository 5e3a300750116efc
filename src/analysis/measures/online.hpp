#pragma once
// The per-run analyses of a campaign row (campaign/run.cpp) as online accumulators over W
// lanes: fitness (85) and tracking errors (metrics.cpp), the QSM band per channel (qsm.cpp)
// and the inputs' saturation, total variation and high-frequency power share
// (chattering.cpp), updated once per sample from what the lane simulator hands its observer
// (sim/lane_sample.hpp), without ever storing a trajectory. O(1) work and memory per sample.
//
// The one implementation of these analyses: metrics.cpp, qsm.cpp and chattering.cpp feed a
// stored trajectory through it (analyse_stored) and add only what a row never reports (sign
// flips and alternations, the FFT's power share), so a row's fields equal theirs bit for
// bit (every unit is built with -ffp-contract=off). The power share is an estimate of the FFT's (docs/design.md, "Online
// analyses"): the energy of a 12th-order Butterworth high-pass's output over the
// mean-removed energy, about 70 flops per input per sample.
// No transcendental function is evaluated per sample (the filter is designed once), so a
// vector lane equals the one-lane (double) result bit for bit.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <optional>
#include <span>
#include <stdexcept>
#include <vector>

#include "sim/lane_ops.hpp"
#include "sim/lane_sample.hpp"
#include "vtolverify/model/types.hpp"

namespace vtol {

// One second-order section, direct form II transposed:
//   y = b0 x + s1,  s1' = b1 x - a1 y + s2,  s2' = b2 x - a2 y.
struct Biquad {
  double b0 = 1.0, b1 = 0.0, b2 = 0.0, a1 = 0.0, a2 = 0.0;
};

/// A Butterworth high-pass of even `order` with its half-power point at `fraction` of the
/// Nyquist frequency (0 < fraction < 1), by the bilinear transform with pre-warping
/// (Omega_c = tan(pi fraction / 2)), as order / 2 cascaded sections with unit gain at
/// Nyquist and an exact zero at DC (numerators k (1, -2, 1)). Throws std::invalid_argument
/// for an odd or non-positive order or a fraction outside (0, 1).
std::vector<Biquad> butterworth_high_pass(int order, double fraction);

// The tracked signals in metrics.hpp's kTr* order: phi, theta, psi, x, y, z (online.cpp
// asserts the order). This header stays clear of sim/trajectory.hpp, whose Sample changes
// size when Eigen sees AVX, so that translation units built for AVX can include it.
inline constexpr int kOnlineTrackedCount = 6;

// Order of the high-pass of the power share (chosen by measurement, docs/design.md).
inline constexpr int kShareFilterOrder = 12;
inline constexpr double kShareFraction = 0.8;  // the band [0.8, 1] f_Nyquist of chattering.cpp

// Which inputs' power share the high-pass estimates: every input; the torques only (what a
// campaign row reports); none (a stored trajectory's share comes from its FFT, chattering.cpp).
enum class ShareInputs { all, torques, none };

/// Fitness (85) from its sums: 100 (1 - sqrt(sum e^2) / sqrt(sum desired^2)), e = desired -
/// actual; undefined without a reference (sum desired^2 = 0).
inline std::optional<double> fitness_from_sums(double err2, double des2) {
  if (!(des2 > 0.0)) return std::nullopt;
  return 100.0 * (1.0 - std::sqrt(err2) / std::sqrt(des2));
}

// The set-up of one lane.
struct FlightSetup {
  std::array<std::optional<double>, kChannelCount> band{};  // QSM band per channel (units of S); none: no band
  double t_s = 0.0;                                          // sample time (s), > 0
};

enum class QsmVerdict { no_band, not_reached, holds, fails };
/// The words of QsmResult::verdict: "no band", "not reached", "holds", "fails".
const char* to_string(QsmVerdict v);

// One lane's analyses: the fields of compute_metrics, analyse_qsm and analyse_chattering
// that a campaign row (RunRow) reports.
struct FlightStats {
  long samples = 0;                                              // logged samples n
  std::array<std::optional<double>, kOnlineTrackedCount> fitness{};   // (85) %, metrics.hpp's kTr* order
  std::optional<double> fitness_average;                         // phi, theta, x, y, z
  std::array<double, kOnlineTrackedCount> max_abs_error{};            // rad or m, metrics.hpp's kTr* order
  std::array<double, kOnlineTrackedCount> rms_error{};                // rad or m, sqrt(sum e^2 / n)
  struct Qsm {
    std::optional<double> band;            // units of S
    std::optional<long> reaching_step;     // first k with |S(k)| <= edge
    double max_abs_after_reaching = 0.0;   // units of S
    double inside_fraction = 0.0;
    QsmVerdict verdict = QsmVerdict::no_band;
  };
  std::array<Qsm, kChannelCount> qsm{};
  struct Input {
    double saturation_fraction = 0.0;    // share of samples with u_applied != u_cmd
    double total_variation_per_s = 0.0;  // sum |u(k) - u(k-1)| / (n t_s)  (N/s or N*m/s)
    double nyquist_power_share = 0.0;    // estimate of the share of power in [0.8, 1] f_Nyquist (0: not estimated)
  };
  std::array<Input, kInputDim> input{};
};

struct Trajectory;  // sim/trajectory.hpp

/// The same analyses of a stored trajectory: its samples fed in order to one lane
/// (FlightAccumulator<double>), so that a campaign row and compute_metrics, analyse_qsm and
/// analyse_chattering come from one implementation. No power share unless asked for: the
/// trajectory analyses take theirs from the FFT.
FlightStats analyse_stored(const Trajectory& traj, const FlightSetup& setup, ShareInputs share = ShareInputs::none);

/// The analyses of W = lanes::width<V> flights, one per lane, accumulated sample by sample.
/// Order: of the power share's high-pass (kept a parameter for the measurements that chose it).
template <class V, int Order = kShareFilterOrder>
class FlightAccumulator {
 public:
  static constexpr std::size_t W = lanes::width<V>;

  /// \param setup one FlightSetup per lane (size W).
  /// \param share the inputs whose power share the high-pass estimates; the others' share is
  /// 0 and their filters are not run.
  explicit FlightAccumulator(std::span<const FlightSetup> setup, ShareInputs share = ShareInputs::all) : share_(share) {
    if (setup.size() != W) throw std::invalid_argument("FlightAccumulator: one FlightSetup per lane");
    n_ = V(0.0);
    for (V* a : {err2_, des2_, max_err_}) std::fill(a, a + kOnlineTrackedCount, V(0.0));
    for (V* a : {reached_, reach_step_, max_after_, inside_, after_}) std::fill(a, a + kChannelCount, V(0.0));
    for (V* a : {clamped_, tv_, prev_, u0_, mean_, m2_, high_, alt_}) std::fill(a, a + kInputDim, V(0.0));
    alt_sign_ = V(1.0);
    std::fill(&z_[0][0][0], &z_[0][0][0] + kInputDim * kSections * 2, V(0.0));
    std::fill(cross_, cross_ + kInputDim, V(0.0));
    std::fill(&step_z_[0][0], &step_z_[0][0] + kSections * 2, V(0.0));
    step_y_ = step2_ = V(0.0);
    const std::vector<Biquad> f = butterworth_high_pass(Order, kShareFraction);
    double r2 = 0.0;  // the largest squared pole radius (a2 of a complex pair)
    for (std::size_t j = 0; j < kSections; ++j) {
      sec_[j] = f[j];
      r2 = std::max(r2, f[j].a2);
    }
    tail_ = static_cast<int>(std::ceil(std::log(1e-20) / std::log(r2)));
    double edge[kChannelCount][W];
    for (std::size_t l = 0; l < W; ++l) {
      if (!(setup[l].t_s > 0.0)) throw std::invalid_argument("FlightAccumulator: t_s must be > 0 s");
      setup_[l] = setup[l];
      for (int ch = 0; ch < kChannelCount; ++ch) {
        // A sample exactly on the band edge counts as inside (qsm.cpp); no band: an edge no
        // |S| is below, so the channel is never reached.
        const auto& b = setup[l].band[ch];
        edge[ch][l] = b ? *b * (1.0 + 1e-9) + 1e-15 : -1.0;
      }
    }
    for (int ch = 0; ch < kChannelCount; ++ch) edge_[ch] = lanes::load_lanes<V>(edge[ch]);
  }

  /// Adds sample k of the lanes marked in `logged` (each lane's k-th logged sample); the
  /// other lanes are left unchanged whatever their values. Branch-free.
  void sample(const lanes::Mask<V>& logged, const LaneSample<V>& s) {
    using lanes::select;
    const V one(1.0), zero(0.0);
    const V k = n_;  // this sample's index in each lane's flight
    const lanes::Mask<V> first = lanes::lane_and(logged, k == zero);
    n_ = select(logged, n_ + one, n_);
    track(logged, s);
    for (int ch = 0; ch < kChannelCount; ++ch) qsm(logged, k, ch, s.S[ch]);
    const V inv_n = one / n_;  // 1 / (k + 1): Welford's weight, shared by the four inputs
    if (share_ != ShareInputs::none) {
      step_y_ = filter(logged, step_z_, one);  // the unit step's response, shared by the inputs
      step2_ = select(logged, step2_ + step_y_ * step_y_, step2_);
    }
    for (int i = 0; i < kInputDim; ++i) input(logged, first, inv_n, i, s.u_cmd[i], s.u_applied[i]);
    alt_sign_ = select(logged, -alt_sign_, alt_sign_);  // (-1)^(k+1)
  }

  /// The analyses of lane `lane` over the samples it logged.
  FlightStats result(std::size_t lane) const;

 private:
  static_assert(Order > 0 && Order % 2 == 0, "the high-pass is a cascade of second-order sections");
  static constexpr std::size_t kSections = Order / 2;

  // Fitness (85) and max |error| of the six tracked signals, in metrics.cpp's operations.
  void track(const lanes::Mask<V>& logged, const LaneSample<V>& s) {
    // phi, theta, psi, x, y, z: the desired values, then the flown ones.
    const V des[kOnlineTrackedCount] = {s.att_d[0], s.att_d[1], s.att_d[2], s.ref_pos[0], s.ref_pos[1], s.ref_pos[2]};
    const V act[kOnlineTrackedCount] = {s.X[kPhi], s.X[kTheta], s.X[kPsi], s.X[kX], s.X[kY], s.X[kZ]};
    for (int j = 0; j < kOnlineTrackedCount; ++j) {
      const V e = des[j] - act[j];
      err2_[j] = lanes::select(logged, err2_[j] + e * e, err2_[j]);
      des2_[j] = lanes::select(logged, des2_[j] + des[j] * des[j], des2_[j]);
      max_err_[j] = lanes::select(logged, lanes::max(max_err_[j], lanes::abs(act[j] - des[j])), max_err_[j]);
    }
  }

  // Channel ch: the first sample with |S| <= edge, then max |S| and the count inside.
  void qsm(const lanes::Mask<V>& logged, const V& k, int ch, const V& S) {
    const V absS = lanes::abs(S);
    const lanes::Mask<V> in = absS <= edge_[ch];
    const lanes::Mask<V> was = reached_[ch] != V(0.0);
    const lanes::Mask<V> now = lanes::lane_and(logged, lanes::lane_or(was, in));  // reached at or before k
    reach_step_[ch] = lanes::select(lanes::lane_and(now, lanes::lane_not(was)), k, reach_step_[ch]);
    reached_[ch] = lanes::select(now, V(1.0), reached_[ch]);
    max_after_[ch] = lanes::select(now, lanes::max(max_after_[ch], absS), max_after_[ch]);
    inside_[ch] = lanes::select(lanes::lane_and(now, in), inside_[ch] + V(1.0), inside_[ch]);
    after_[ch] = lanes::select(now, after_[ch] + V(1.0), after_[ch]);
  }

  // Input i: saturation count, total variation, and the power share's sums: the high-pass
  // output's energy, its cross sum with the unit step's response, the mean-removed energy
  // (Welford) and the Nyquist bin. Both run on d = u - u(0): the filter started in the
  // steady state of the first sample (its gain at DC is exactly 0), and no large offset
  // (u_t ~ m g) squared; high_energy then moves the signal's past and future to its mean.
  void input(const lanes::Mask<V>& logged, const lanes::Mask<V>& first, const V& inv_n, int i, const V& u_cmd,
             const V& u) {
    using lanes::select;
    clamped_[i] = select(lanes::lane_and(logged, u != u_cmd), clamped_[i] + V(1.0), clamped_[i]);
    const lanes::Mask<V> later = lanes::lane_and(logged, lanes::lane_not(first));
    tv_[i] = select(later, tv_[i] + lanes::abs(u - prev_[i]), tv_[i]);
    prev_[i] = select(logged, u, prev_[i]);
    u0_[i] = select(first, u, u0_[i]);
    const V d = u - u0_[i];
    const V delta = d - mean_[i];
    const V mean = mean_[i] + delta * inv_n;
    m2_[i] = select(logged, m2_[i] + delta * (d - mean), m2_[i]);
    mean_[i] = select(logged, mean, mean_[i]);
    alt_[i] = select(logged, alt_[i] + alt_sign_ * d, alt_[i]);  // the DFT's Nyquist bin of d
    if (!estimates_share(i)) return;
    const V y = filter(logged, z_[i], d);
    high_[i] = select(logged, high_[i] + y * y, high_[i]);
    cross_[i] = select(logged, cross_[i] + y * step_y_, cross_[i]);
  }

  bool estimates_share(int i) const {
    return share_ == ShareInputs::all || (share_ == ShareInputs::torques && i != kUt);
  }

  // One step of the cascade with states z (updated in the logged lanes); returns its output.
  V filter(const lanes::Mask<V>& logged, V (&z)[kSections][2], V x) const {
    for (std::size_t j = 0; j < kSections; ++j) {
      const Biquad& c = sec_[j];
      const V y = V(c.b0) * x + z[j][0];
      const V s1 = V(c.b1) * x - V(c.a1) * y + z[j][1];
      const V s2 = V(c.b2) * x - V(c.a2) * y;
      z[j][0] = lanes::select(logged, s1, z[j][0]);
      z[j][1] = lanes::select(logged, s2, z[j][1]);
      x = y;
    }
    return x;
  }

  // The share as chattering.cpp's one-sided periodogram counts it: bins 1 .. n/2, each
  // carrying half its two-sided power but the Nyquist bin (n even) all of it, so with
  // X_N = sum (-1)^k u_k:  (n high + X_N^2) / (n total + X_N^2), and high / total for odd
  // n. The FFT's rules: no share under 4 samples or without power; at most 1 (the filter's
  // start-up can add a few samples' worth above the mean-removed energy).
  static double share(double n, double high, double total, double alt) {
    if (!(n >= 4.0 && total > 0.0)) return 0.0;
    const double ny = std::fmod(n, 2.0) == 0.0 ? alt * alt : 0.0;
    return std::min(1.0, (n * high + ny) / (n * total + ny));
  }

  // The high-pass output's energy of lane `lane`'s input i as if the signal had been its own
  // mean c before k = 0 and after its end: by linearity the output is y - c s (s the unit
  // step's response), whose energy is sum y^2 - 2 c sum y s + c^2 sum s^2 over the flight,
  // plus the ring-down from the final state z - c z_s with input c (the steady part stays
  // at rest): without that tail the energy still inside the filter at the end is lost.
  double high_energy(int i, std::size_t lane) const {
    const double c = lane_value(mean_[i], lane);
    double e = lane_value(high_[i], lane) - 2.0 * c * lane_value(cross_[i], lane) + c * c * lane_value(step2_, lane);
    double z[kSections][2];
    for (std::size_t j = 0; j < kSections; ++j)
      for (int q = 0; q < 2; ++q) z[j][q] = lane_value(z_[i][j][q], lane) - c * lane_value(step_z_[j][q], lane);
    for (int k = 0; k < tail_; ++k) {
      double x = 0.0;
      for (std::size_t j = 0; j < kSections; ++j) {
        const Biquad& b = sec_[j];
        const double y = b.b0 * x + z[j][0];
        z[j][0] = b.b1 * x - b.a1 * y + z[j][1];
        z[j][1] = b.b2 * x - b.a2 * y;
        x = y;
      }
      e += x * x;
    }
    return std::max(0.0, e);
  }

  static double lane_value(const V& v, std::size_t lane) {
    double d[W];
    lanes::store_lanes(v, d);
    return d[lane];
  }

  std::array<FlightSetup, W> setup_{};
  std::array<Biquad, kSections> sec_{};
  int tail_ = 0;  // samples of ring-down after the end: the slowest pole's radius r^tail <= 1e-10
  // Every sum starts at 0 in every lane (set by the constructor: an xsimd batch's default
  // constructor leaves it unset).
  ShareInputs share_ = ShareInputs::all;
  V n_;
  V err2_[kOnlineTrackedCount], des2_[kOnlineTrackedCount], max_err_[kOnlineTrackedCount];
  V edge_[kChannelCount], reached_[kChannelCount], reach_step_[kChannelCount];
  V max_after_[kChannelCount], inside_[kChannelCount], after_[kChannelCount];
  V clamped_[kInputDim], tv_[kInputDim], prev_[kInputDim], u0_[kInputDim];
  V mean_[kInputDim], m2_[kInputDim], high_[kInputDim], alt_[kInputDim], alt_sign_;
  V z_[kInputDim][kSections][2];
  V cross_[kInputDim], step_z_[kSections][2], step_y_, step2_;
};

template <class V, int Order>
FlightStats FlightAccumulator<V, Order>::result(std::size_t lane) const {
  if (lane >= W) throw std::out_of_range("FlightAccumulator::result: no such lane");
  FlightStats r;
  const double n = lane_value(n_, lane);
  r.samples = static_cast<long>(n);
  for (int j = 0; j < kOnlineTrackedCount; ++j) {
    const double err2 = lane_value(err2_[j], lane);
    r.fitness[j] = fitness_from_sums(err2, lane_value(des2_[j], lane));  // (85)
    r.max_abs_error[j] = lane_value(max_err_[j], lane);
    if (n > 0.0) r.rms_error[j] = std::sqrt(err2 / n);
  }
  double sum = 0.0;
  bool all = true;
  for (int j : {0, 1, 3, 4, 5}) {  // phi, theta, x, y, z
    all = all && r.fitness[j].has_value();
    if (all) sum += *r.fitness[j];
  }
  if (all) r.fitness_average = sum / 5.0;
  for (int ch = 0; ch < kChannelCount; ++ch) {
    FlightStats::Qsm& q = r.qsm[ch];
    q.band = setup_[lane].band[ch];
    if (!q.band) continue;  // verdict no_band
    if (lane_value(reached_[ch], lane) == 0.0) {
      q.verdict = QsmVerdict::not_reached;
      continue;
    }
    q.reaching_step = static_cast<long>(lane_value(reach_step_[ch], lane));
    q.max_abs_after_reaching = lane_value(max_after_[ch], lane);
    const double inside = lane_value(inside_[ch], lane), count = lane_value(after_[ch], lane);
    q.inside_fraction = inside / count;
    q.verdict = inside == count ? QsmVerdict::holds : QsmVerdict::fails;
  }
  if (n == 0.0) return r;
  for (int i = 0; i < kInputDim; ++i) {
    FlightStats::Input& in = r.input[i];
    in.saturation_fraction = lane_value(clamped_[i], lane) / n;
    in.total_variation_per_s = lane_value(tv_[i], lane) / (n * setup_[lane].t_s);
    in.nyquist_power_share =
        estimates_share(i) ? share(n, high_energy(i, lane), lane_value(m2_[i], lane), lane_value(alt_[i], lane)) : 0.0;
  }
  return r;
}

}  // namespace vtol
