#include "vtolverify/studies/variants.hpp"

#include <chrono>
#include <cstdio>
#include <memory>

#include "vtolverify/output/format.hpp"

namespace vtol {

namespace {

bool has_table1_inertias(const PlantParams& p) {
  const PlantParams table1;
  return p.I_x == table1.I_x && p.I_y == table1.I_y && p.I_z == table1.I_z;
}

void set_plausible(PlantParams& p) {
  p.I_x = kPlausibleIxy;
  p.I_y = kPlausibleIxy;
  p.I_z = kPlausibleIz;
}

}  // namespace

Scenario plausible_inertia(const Scenario& base) {
  Scenario s = base;
  set_plausible(s.plant);
  if (s.controller_model) set_plausible(*s.controller_model);
  return s;
}

std::vector<VariantResult> run_variants(const Scenario& base, const ReportOptions& opts) {
  VariantResult v;
  v.name = "plausible_inertia";
  v.description = "I_x = I_y = " + fmt(kPlausibleIxy, "%g") + " kg*m^2, I_z = " + fmt(kPlausibleIz, "%g") +
                  " kg*m^2 instead of Table 1's (errata E26); everything else as in the base scenario";
  if (!has_table1_inertias(base.plant)) {
    v.skipped = "the scenario's inertias are not Table 1's; the variant replaces Table 1's values only";
    return {v};
  }
  const auto start = std::chrono::steady_clock::now();
  if (opts.progress) std::fprintf(stderr, "the grid again with plausible inertias (errata E26)...\n");
  ReportOptions inner = opts;
  inner.variants = false;
  inner.repair.own.reset();  // the file's own case is flown once, with its own inertias
  auto d = std::make_shared<const ReportData>(run_report(plausible_inertia(base), inner));
  if (!d->complete()) {
    v.skipped = "interrupted by signal " + std::to_string(d->interrupted_by) + " before its grid finished";
    return {v};
  }
  v.data = std::move(d);  // judged by judge_variants (judgement/findings.hpp)
  v.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return {v};
}

}  // namespace vtol
