#pragma once
// What a user requires of a controller before signing it off (`[requirements]` in a scenario,
// `--require KEY=VALUE`; an extension beyond the paper, which states no requirement). `tune`
// designs to them and `assess` judges against them (analysis/linear/margins.hpp evaluates the loop
// margins; the certificate the rest).
//
// Every key is one entry of kRequirementFields: the TOML reader, validate(), to_json and the
// tuned scenario's TOML all read the table, so a new requirement is one entry here (and the
// code that judges it).
#include <array>

namespace vtol {

struct Requirements {
  double damping_ratio = 0.5;     // zeta of each outer pair (x, y) under ZOH, at least
  double spectral_radius = 0.99;  // every linearised loop's radius under ZOH, at most (per sample)
  double delay_margin = 0.5;      // an input delay of this many t_s keeps every loop stable, at least
  double gain_margin_low = 0.7;   // every loop stays stable for an actuator gain in
  double gain_margin_high = 1.4;  //   [gain_margin_low, gain_margin_high] (one actuator at a time)
  double region = 0.10;           // a certified box of initial offsets in x and in y, at least (m)
  // The band on |S_c| each channel must keep (m/s for z, rad/s otherwise); 0: the band the
  // law's own design model predicts under the hold, beta times the Euler band (36), (66)-(68),
  // beta = 1 + lambda t_s / 2 (the held disturbance's t_s beta d per step; `assess`).
  double band_z = 0.0, band_phi = 0.0, band_theta = 0.0, band_psi = 0.0;
  // The largest certified (or flown, or witnessed) band over the band above that signs off:
  // the design model leaves out what the certificate counts (the coupling, the drift's
  // change, the references, the rounding), a few per cent at the paper's cases.
  double band_ratio = 1.1;
  double band(int channel) const {
    const double b[4] = {band_z, band_phi, band_theta, band_psi};
    return b[channel];
  }
};

/// What accepts every stable loop: no damping, radius 1, no delay, the actuator gain 1 only,
/// no region, the design bands (the report's band comparisons of tuned gains, section 5d).
inline Requirements stability_only() {
  Requirements r;
  r.damping_ratio = 0.0;
  r.spectral_radius = 1.0;
  r.delay_margin = 0.0;
  r.gain_margin_low = r.gain_margin_high = 1.0;
  r.region = 0.0;
  return r;
}

struct RequirementField {
  const char* key;                 // under [requirements]
  double Requirements::*member;
  const char* unit;                // SI, or "t_s", or "" (a ratio)
  double min, max;                 // the admissible values (closed unless open_min / open_max)
  bool open_min, open_max;
  const char* help;
};

inline constexpr std::array<RequirementField, 11> kRequirementFields = {{
    {"damping_ratio", &Requirements::damping_ratio, "", 0.0, 10.0, false, false,
     "least damping ratio of the outer pairs x, y under ZOH"},
    {"spectral_radius", &Requirements::spectral_radius, "", 0.0, 1.0, true, false,
     "largest spectral radius per sample of every linearised loop under ZOH"},
    {"delay_margin", &Requirements::delay_margin, "t_s", 0.0, 1.0, false, true,
     "least input delay, in sample times, that every loop tolerates (delays below one sample are modelled)"},
    {"gain_margin_low", &Requirements::gain_margin_low, "", 0.0, 1.0, true, false,
     "every loop is stable down to this actuator gain"},
    {"gain_margin_high", &Requirements::gain_margin_high, "", 1.0, 100.0, false, false,
     "every loop is stable up to this actuator gain"},
    {"region", &Requirements::region, "m", 0.0, 10.0, false, false,
     "least certified initial offset in x and in y"},
    {"band_z", &Requirements::band_z, "m/s", 0.0, 1e3, false, false,
     "the band on |S_z| to keep (0: the design model's under the hold)"},
    {"band_phi", &Requirements::band_phi, "rad/s", 0.0, 1e3, false, false,
     "the band on |S_phi| to keep (0: the design model's under the hold)"},
    {"band_theta", &Requirements::band_theta, "rad/s", 0.0, 1e3, false, false,
     "the band on |S_theta| to keep (0: the design model's under the hold)"},
    {"band_psi", &Requirements::band_psi, "rad/s", 0.0, 1e3, false, false,
     "the band on |S_psi| to keep (0: the design model's under the hold)"},
    {"band_ratio", &Requirements::band_ratio, "", 1.0, 100.0, false, false,
     "the largest certified, flown or witnessed band over the band to keep that signs off"},
}};

}  // namespace vtol
