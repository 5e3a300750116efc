#pragma once
// A run's results as text: trajectory.csv and summary.json (written with io/files.hpp's
// write_file_atomic). Numbers are in shortest round-trip form; a non-finite value is never
// written (the simulator stops before one is logged; JSON writes null for undefined values).
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "vtolverify/analysis/measures/metrics.hpp"
#include "vtolverify/analysis/measures/qsm.hpp"
#include "vtolverify/io/files.hpp"
#include "vtolverify/model/scenario.hpp"
#include "vtolverify/sim/trajectory.hpp"

namespace vtol {

/// The CSV text of a trajectory: one header row with units, then one row per sample.
std::string trajectory_csv(const Trajectory& traj);

// ---- The verdict of one flight ------------------------------------------------------------
// A run's `status` says only whether the integration reached T. The verdict also asks whether
// the flight tracked and whether the paper's analysis applies to it:
//   failed   status is not ok, or tracking_error: max |e_a| > kTrackingRelative * range(a_d)
//            + kTrackingFloor on a position axis a in {x, y, z} (range: max - min of the
//            reference a_d over the logged samples). 10 % of the mission's extent is an error
//            no reader would call tracking (the paper's flights stay within 1 %); the 0.1 m
//            floor keeps an axis whose reference barely moves (y_d of a hover) from failing on
//            centimetres; or gains_inadmissible: a check-gains condition that decides
//            admissibility (analysis/linear/admissibility.hpp decides_admissibility, on the ZOH loop
//            for the hybrid plant, the Euler loop for the Euler plant, sliding-loop scope)
//            fails, one entry per condition: the flight is outside what its gains are
//            admissible for (a loop unstable under the plant flown, or the sgn law's switching
//            step beyond the torque range), even where the torque limits keep it bounded;
//   warning  status ok, tracking within the rule, the gains admissible, and one of:
//            sample_time_coarse   t_s lambda_c > kMaxTsLambda on a sliding channel (the Euler
//                                 surface pole 1 - t_s lambda_c (31) is negative: past the
//                                 deadbeat limit the design model no longer resembles the flown
//                                 loop), or fewer than kMinSamplesPerFlight samples over T;
//            band_fails           a channel with a band leaves it after reaching it;
//   ok       none of these.
inline constexpr double kTrackingRelative = 0.10;  // share of the reference's range per axis
inline constexpr double kTrackingFloor = 0.1;      // m
inline constexpr double kMaxTsLambda = 1.0;        // t_s lambda_c (dimensionless)
inline constexpr long kMinSamplesPerFlight = 100;  // round(T / t_s)

struct RunWarning {
  std::string code;     // tracking_error, gains_inadmissible, sample_time_coarse, band_fails, status
  std::string message;  // one line naming the quantity, its value and its limit
};

struct RunVerdict {
  std::string verdict = "ok";  // ok | warning | failed
  std::vector<RunWarning> warnings;
};

/// The QSM band analysis of each sliding channel z, phi, theta, psi (ChannelIndex): the band
/// is qsm_band of the scenario's law, gains, t_s and disturbance bounds, as the report's and
/// the campaign's (units of S: m/s for z, rad/s for the angles).
std::array<QsmResult, kChannelCount> run_bands(const Scenario& s, const Trajectory& traj);

/// The verdict of a flight (above).
RunVerdict run_verdict(const Scenario& s, const Trajectory& traj, const Metrics& m,
                       const std::array<QsmResult, kChannelCount>& bands);

/// summary.json: status, verdict and warnings, metrics, the sliding bands, integrator,
/// solver statistics, wall time, resolved configuration, program and SUNDIALS versions.
nlohmann::json summary_json(const Scenario& s, const Trajectory& traj, const Metrics& m);

/// A run's trajectory.csv read back for its figures (`vtolverify plot`): per sample the
/// columns t [s], x, y, z, x_d, y_d, z_d [m], phi, theta, psi, phi_d, theta_d [rad], u_t [N],
/// tau_phi, tau_theta, tau_psi [N*m], S_z [m/s], S_phi, S_theta, S_psi [rad/s] (the 21st
/// entry unused), and the bands of the summary.json beside it where it has them.
struct RunFile {
  std::vector<std::array<double, 21>> rows;
  std::array<std::optional<double>, kChannelCount> bands{};
};
/// On bad input nullopt, with `error` naming the file and the line or column.
std::optional<RunFile> read_run_file(const std::filesystem::path& csv, std::string& error);

}  // namespace vtol
