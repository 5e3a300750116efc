// Part of the instruction-set units (analysis/lanes/lanes.hpp): one vector of runs, flown and
// analysed. V is the unit's vector type.
namespace vtol::detail {
namespace {

// The analyses, and the positions and instants of the runs that record them (for the CVODE
// check and the robustness verdicts).
template <class V>
struct LaneObserver {
  static constexpr std::size_t W = lanes::width<V>;
  FlightAccumulator<V> acc;
  double* positions[W];
  double* times[W];
  long k[W];
  bool recording = false;  // some lane records its positions
  void sample(const lanes::Mask<V>& logged, const LaneSample<V>& s) {
    acc.sample(logged, s);
    if (!recording) return;
    bool m[W];
    lanes::store_mask_lanes<V>(logged, m);
    double p[3][W], t[W];
    for (int a = 0; a < 3; ++a) lanes::store_lanes(s.X[a], p[a]);
    lanes::store_lanes(s.t, t);
    for (std::size_t l = 0; l < W; ++l) {
      if (!m[l]) continue;
      if (positions[l] != nullptr) {
        for (int a = 0; a < 3; ++a) positions[l][3 * k[l] + a] = p[a][l];
      }
      if (times[l] != nullptr) times[l][k[l]] = t[l];
      ++k[l];
    }
  }
};

template <class V>
void fly_vector(const LaneJob* jobs, std::size_t n, LaneResult* out) {
  constexpr std::size_t W = lanes::width<V>;
  const LaneRun* runs[W];
  FlightSetup setup[W];
  for (std::size_t l = 0; l < W; ++l) {
    const LaneJob& j = jobs[l < n ? l : 0];
    runs[l] = j.run;
    setup[l] = j.setup;
  }
  LaneFlight<V> flight(runs, n);
  // The row reports the torques' power shares only: the thrust's filter is not run.
  LaneObserver<V> obs{FlightAccumulator<V>(std::span<const FlightSetup>(setup, W), ShareInputs::torques), {}, {}, {}};
  for (std::size_t l = 0; l < W; ++l) {
    obs.positions[l] = l < n ? jobs[l].positions : nullptr;
    obs.times[l] = l < n ? jobs[l].times : nullptr;
    obs.k[l] = 0;
    obs.recording = obs.recording || obs.positions[l] != nullptr || obs.times[l] != nullptr;
  }
  flight.fly(obs);
  for (std::size_t l = 0; l < n; ++l) {
    out[l].outcome = flight.outcome(l);
    out[l].stats = obs.acc.result(l);
  }
}

}  // namespace
}  // namespace vtol::detail
