#pragma once
// `vtolverify certify` and the report's "Certificates" section: for each sliding channel of
// a scenario, the sandwich
//   witness_band <= sup over admissible disturbances of max_k |S_c(k)| <= certified_band
// and the verdict on the paper's claim that S_c stays in the Euler-model band (qsm.hpp) on
// the true plant:
//   holds (certified)   the certified band is within the Euler band (over the horizon the
//                       certificate reaches: certificate.hpp);
//   fails (witness)     the falsifier found an admissible signal that leaves the Euler band;
//   undecided           neither, with the certificate's reason.
// The lower end comes from falsifier.hpp (CMA-ES over per-sample values on a window, the
// ARCH-COMP protocol), the upper from certificate.hpp. The witness is confirmed on CVODE and
// saved as a disturbance table that `simulate --disturbance-table` replays; its lower end
// (witness_band) is the CVODE value less a tolerance ladder's error estimate, so the left
// inequality holds to that estimate, not by proof, except where the witness is replayed on the
// exact map in ball arithmetic (psi with w_psi = 0: a proven lower end). A witness whose lower
// end is above its certified band, its flight within the proof's horizon, would indicate a
// wrong proof: it is reported (`contradiction`), never hidden.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "vtolverify/analysis/proofs/certificate.hpp"
#include "vtolverify/analysis/searches/falsifier.hpp"
#include "vtolverify/analysis/searches/horizon_falsifier.hpp"
#include "vtolverify/model/scenario.hpp"
#include "vtolverify/sim/trajectory.hpp"

namespace vtol {

struct CertifyRunOptions {
  std::vector<int> channels = {kChZ, kChPhi, kChTheta, kChPsi};
  CertifyOptions certificate;
  FalsifierOptions falsifier;
  bool falsify = true;
  // The horizon falsifier (horizon_falsifier.hpp) after the channels, with the falsifier on,
  // on the hybrid plant where a channel is certified and some d_c > 0 (else
  // CertifyRun::horizon_skipped says why); its budget 0: not run.
  HorizonFalsifierOptions horizon{.budget = 0};
};

struct ChannelVerdict {
  int channel = 0;
  std::optional<double> euler_band;     // the paper's claim (units of S_c)
  ChannelCertificate certificate;
  std::optional<FalsifierResult> falsifier;
  double nominal_max = 0.0;             // the scenario's own flight, every sample
  std::string verdict;                  // holds (certified ...) | fails (witness) | undecided
  std::optional<double> tightness;      // certified / witness
  std::optional<double> witness_outer_ratio;  // the witness flight's outer loop against the certified enclosure
  // The witness replayed on the exact map in Arb (exact_replay_peak: psi with w_psi = 0): then
  // witness_band is this proven lower end, and witness_error the flown value's distance to it.
  bool witness_proven = false;
  bool contradiction = false;           // witness above the certified band
};

struct CertifyRun {
  Scenario scenario;
  Certificate certificate;
  std::vector<ChannelVerdict> channels;
  double seconds = 0.0;
  bool interrupted = false;  // a stop request cut the falsifier's trials short (its results are partial)
  std::optional<HorizonFalsifierResult> horizon;  // when asked for and something is certified
  std::string horizon_skipped;  // asked for but not run: why (the Euler plant, nothing certified, every d_c 0)
  bool contradiction() const;  // a witness, or the horizon witness, out of its certificate
};

/// Certifies and falsifies the scenario's channels. The falsifier counts a trial falsified
/// at its first flight above the Euler band and searches on to its budget; it stops early
/// only above the certified band (a contradiction). Throws std::runtime_error only on a
/// failure of the machinery (not on undecided).
CertifyRun run_certify(const Scenario& s, const CertifyRunOptions& o);

/// The verdict rule of the header, from its three inputs.
std::string certify_verdict(const std::optional<double>& euler_band, const ChannelCertificate& cert,
                            const std::optional<double>& witness);

}  // namespace vtol
