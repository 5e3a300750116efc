#include "vtolverify/studies/certify.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <memory>
#include <stdexcept>

#include "vtolverify/analysis/measures/qsm.hpp"
#include "vtolverify/io/files.hpp"
#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/model/disturbance_table.hpp"
#include "vtolverify/sim/simulator.hpp"

#include "vtolverify/output/format.hpp"

namespace vtol {

std::string certify_verdict(const std::optional<double>& euler_band, const ChannelCertificate& cert,
                            const std::optional<double>& witness) {
  if (!euler_band) return "undecided";  // no band is claimed (|k1| >= 1)
  // The paper's band is a claim about its law in exact arithmetic: judged by that law's
  // certificate (the flown loop's is larger by the rounding, which the outputs state).
  const std::optional<double>& band = cert.exact_band ? cert.exact_band : cert.band;
  if (band && *band <= *euler_band) return "holds (certified)";
  if (witness && *witness > *euler_band) return "fails (witness)";
  return "undecided";
}

CertifyRun run_certify(const Scenario& s, const CertifyRunOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  CertifyRun run;
  run.scenario = s;
  run.certificate = certify(s, o.channels, o.certificate);
  std::shared_ptr<const Trajectory> calm;  // the falsifier's calm flight, one for every channel
  for (std::size_t i = 0; i < o.channels.size(); ++i) {
    const int c = o.channels[i];
    ChannelVerdict v;
    v.channel = c;
    v.certificate = run.certificate.channels[i];
    v.nominal_max = run.certificate.nominal_max_abs_S[c];
    // The Euler band: where the reaching law's image is exact (k1 <= 0 <= k2, header of
    // certificate.hpp) the least verified invariant interval, equal to qsm_band to its
    // stopping rule (1e-14) and comparable with a certificate bit for bit on the Euler plant;
    // elsewhere qsm_band.
    const double k1 = s.controller.gains.k1[c], k2 = s.controller.gains.k2[c], d = s.disturbance.ch[c].bound();
    v.euler_band = k1 <= 0.0 && k2 >= 0.0
                       ? euler_certified_band(k1, k2, s.sim.t_s, d, s.controller.type == ControllerType::dtsmc)
                       : qsm_band(s.controller.type, k1, k2, s.sim.t_s, d);
    std::optional<double> witness;
    if (o.falsify && s.sim.plant == PlantKind::hybrid) {
      if (!calm) calm = std::make_shared<const Trajectory>(falsifier_calm_flight(s));
      FalsifierOptions fo = o.falsifier;
      fo.calm = calm;
      fo.threshold = v.euler_band;           // counted: the paper's claim falsified
      fo.stop_at = v.certificate.logged_band ? v.certificate.logged_band : v.certificate.band;  // only past a proof
      v.falsifier = falsify(s, c, fo);
      FalsifierResult& f = *v.falsifier;
      if (const std::optional<double> exact =
              exact_replay_peak(f.replay, c, f.witness, static_cast<long>(f.replay.sim.T / s.sim.t_s + 0.5))) {
        f.witness_band = *exact;  // proven: where the map is exact, the witness's lower end needs no ladder
        f.witness_error = f.witness_flown - *exact;
        v.witness_proven = true;
      }
      witness = f.witness_band;
      const Trajectory tr = simulate(v.falsifier->replay);
      const double until = v.certificate.band ? v.certificate.until : 0.0;
      const Certificate& C = run.certificate;
      v.witness_outer_ratio = outer_ratio(measure_outer_envelope(tr, v.falsifier->replay, until), C.logged_outer());
      if (v.certificate.band && v.falsifier->replay.sim.T <= until) {  // the witness flies within the proof's horizon
        // The witness is a flight of the flown law (or, proven, of the exact map below it): the
        // bound a logged S obeys.
        const double logged = v.certificate.logged_band.value_or(*v.certificate.band);
        v.contradiction = *witness > logged;
        if (*witness > 0.0) v.tightness = logged / *witness;
      }
    }
    v.verdict = certify_verdict(v.euler_band, v.certificate, witness);
    run.channels.push_back(std::move(v));
  }
  const bool certified = std::any_of(run.certificate.channels.begin(), run.certificate.channels.end(),
                                     [](const ChannelCertificate& c) { return c.band.has_value(); });
  if (o.falsify && o.horizon.budget > 0) {
    const DistVec d = s.disturbance.bounds();
    if (s.sim.plant != PlantKind::hybrid) {
      run.horizon_skipped = "the horizon falsifier searches the true plant only (this scenario flies the Euler plant)";
    } else if (!certified) {
      run.horizon_skipped = "no channel is certified: no bound to falsify";
    } else if (d.maxCoeff() <= 0.0) {
      run.horizon_skipped = "every disturbance bound d_c is 0: nothing to search";
    } else if (!stop_requested()) {
      run.horizon = falsify_horizon(s, run.certificate, o.horizon);
    }
  }
  run.interrupted = stop_requested();
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

bool CertifyRun::contradiction() const {
  return (horizon && horizon->contradiction) ||
         std::any_of(channels.begin(), channels.end(), [](const ChannelVerdict& v) { return v.contradiction; });
}

}  // namespace vtol
