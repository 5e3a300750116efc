#pragma once
// Internal to the judgement: the rules of the suite's own findings (own_findings.cpp),
// registered with the paper's claims by findings.cpp.
#include "vtolverify/judgement/findings.hpp"

namespace vtol {

/// F21: every certified band holds for every admissible disturbance (section 5c).
FindingVerdict band_for_every_disturbance(const ReportData& d);
/// F22: the law derived on the exact ZOH model repairs (84) at the coarse t_s (section 5d).
FindingVerdict zoh_design_repairs_84(const ReportData& d);
/// F23: gains tuned per t_s are certified no wider than the better of (84) and (86).
FindingVerdict tuned_gains_beat_the_paper(const ReportData& d);

}  // namespace vtol
