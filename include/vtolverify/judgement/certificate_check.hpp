#pragma once
// A flight judged against a certificate (`simulate --check-certificate`): is the flight the
// certificate's, and does it stay within every certified bound?
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vtolverify/analysis/proofs/certificate.hpp"
#include "vtolverify/model/scenario.hpp"
#include "vtolverify/sim/trajectory.hpp"

namespace vtol {

/// A flight against a certify.json (`simulate --check-certificate`): for every certified
/// channel, max_k |S_c(k)| against certified_band and max_k |e_c(k)| against e_bound, at the
/// logged samples (the certificate's horizon); an undecided channel is named, not checked.
/// The flight is flown on CVODE twice, at the scenario's tolerances (`t`) and at tolerances
/// 100 times tighter (`fine`); a bound is violated when the peak less their difference (the
/// ladder's estimate of the integration error) is above it.
struct CertificateCheck {
  std::vector<std::string> lines;       // one per channel of the certificate
  std::optional<std::string> violation;  // the first bound exceeded, earliest sample first
};
/// Throws std::invalid_argument naming the problem when `certificate` (certify.json) is not
/// about the scenario `s` flies: the first key of its scenario that differs (the
/// disturbance, T, the integrator, the solvers and the seed may differ), or a disturbance
/// bound of `s` above the certificate's d_c.
void check_certificate_scenario(const nlohmann::json& certificate, const Scenario& s);
/// `s` is the flight's scenario (for the outer loop's predicted quantities, measured as
/// measure_outer_envelope measures them).
CertificateCheck check_flight(const nlohmann::json& certificate, const Trajectory& t, const Trajectory& fine,
                              const Scenario& s);
}  // namespace vtol
