#pragma once
// The report's repair (section 5d): the law derived on the exact zero-order-hold model
// (controller.design_model = zoh, errata E28; an extension beyond the paper) flown and
// certified at every grid sample time, with the paper's gains and with gains synthesised for
// that t_s (tuning.hpp, band objective, lambda free in [lambda_84 / 2, min(2 lambda_84,
// 1.99 / t_s)], so that (86)'s surface is among the candidates). Every cell: DTQSMC, consistent feed-forward, the
// base scenario's disturbance, the true plant (CVODE), and as a baseline the paper's Euler
// design with (84).
//
// Per cell and channel after reaching (the flight starts on the surface, so every sample):
//   max|S| against the Euler-model band qsm_band (qsm.hpp) of the same gains and t_s;
//   the saturation share and the sign-flip rate of the channel's input (chattering.hpp);
//   the certified band (certificate.hpp) and the certificate's status.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "vtolverify/analysis/proofs/certificate.hpp"
#include "vtolverify/analysis/searches/tuning.hpp"
#include "vtolverify/model/scenario.hpp"

namespace vtol {

struct RepairOptions {
  bool enabled = true;
  int tune_budget = 1500;  // evaluations per channel of the gain search
  // A scenario file's own case (`report --config tuned.toml`): flown exactly as given (its
  // gains, t_s, law, feed-forward, design model and plant) and certified, as cell "scenario".
  std::optional<Scenario> own;
};

struct RepairChannel {
  double max_abs_S = 0;              // over every sample of the flight, units of S
  double max_abs_S_t = 0;            // the sample that sets it, t_k (s): the first step's t_s is the
                                     // transient t_s beta delta(0) from rest, not the band
  std::optional<double> euler_band;  // qsm_band of the gains (units of S); nullopt: none
  double saturation_share = 0;       // of the channel's input (u_t for z, the torque otherwise)
  double sign_flip_rate = 0;         // of the same input
  std::optional<double> certified;   // the certificate's band (units of S)
  std::string certificate_status;    // certified | certified under ... | undecided
  std::string reason;                // why undecided
};

struct RepairCell {
  std::string gains;   // paper84 | paper86 | tuned | scenario (RepairOptions::own)
  double ts = 0.0;     // s
  DesignModel design = DesignModel::zoh;
  Gains used;          // the gains flown
  std::string status;  // the flight's RunStatus
  std::array<RepairChannel, 4> ch{};
};

struct RepairData {
  RepairOptions options;
  std::vector<RepairCell> cells;  // per t_s: paper84 euler, paper84 zoh, paper86 zoh, tuned zoh; then scenario
  std::vector<TuneResult> tuned;  // per t_s of the grid, the search's result (its feasibility)
  std::size_t planned = 0;
  bool interrupted = false;
  double wall_s = 0.0;
};

/// The scenario of one cell: `base` with the gains, t_s and design; DTQSMC, consistent FF, hybrid, CVODE.
Scenario repair_scenario(const Scenario& base, const Gains& gains, double ts, DesignModel design);
/// Tunes at each grid t_s, then flies and certifies every cell on `jobs` threads.
RepairData run_repair(const Scenario& base, const RepairOptions& o, int jobs, bool progress);

}  // namespace vtol
