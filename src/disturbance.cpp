#include "vtolverify/disturbance.hpp"

#include <cmath>

namespace vtol {

double ChannelDisturbance::value(double t) const {
  switch (kind) {
    case DistKind::none: return 0.0;
    case DistKind::sine: return amplitude * std::sin(omega * t);
    case DistKind::cosine: return amplitude * std::cos(omega * t);
    case DistKind::constant: return amplitude;
  }
  return 0.0;
}

double ChannelDisturbance::bound() const {
  return kind == DistKind::none ? 0.0 : std::abs(amplitude);
}

Disturbance Disturbance::paper() {
  Disturbance d;
  d.ch[kChZ] = {DistKind::sine, 0.1, 1.0};
  d.ch[kChPhi] = {DistKind::sine, 0.1, 1.0};
  d.ch[kChTheta] = {DistKind::cosine, 0.12, 1.0};
  d.ch[kChPsi] = {DistKind::cosine, 0.06, 1.0};
  return d;
}

const char* to_string(DistKind k) {
  switch (k) {
    case DistKind::none: return "none";
    case DistKind::sine: return "sin";
    case DistKind::cosine: return "cos";
    case DistKind::constant: return "constant";
  }
  return "?";
}

}  // namespace vtol
