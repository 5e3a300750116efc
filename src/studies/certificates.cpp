#include "vtolverify/studies/certificates.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "studies/parallel.hpp"
#include "vtolverify/studies/grid.hpp"

namespace vtol {

namespace {

// The four series of every channel of `gains` over the cells, in the cells' order.
BandSlopes band_slopes(const std::vector<CertificateCell>& cells, const std::string& gains, int c) {
  std::vector<double> ts;
  std::array<std::vector<std::optional<double>>, 4> y;
  for (const CertificateCell& cell : cells) {
    if (cell.gains != gains) continue;
    for (const ChannelVerdict& v : cell.run.channels) {
      if (v.channel != c) continue;
      ts.push_back(cell.ts);
      y[0].push_back(v.euler_band);
      y[1].push_back(v.certificate.band);
      y[2].push_back(v.falsifier ? std::optional<double>(v.falsifier->witness_band) : std::nullopt);
      y[3].push_back(v.nominal_max);
    }
  }
  BandSlopes out{gains, c, {}};
  for (std::size_t k = 0; k < 4; ++k) out.slope[k] = loglog_slope(ts, y[k]);
  return out;
}

}  // namespace

Scenario certificate_scenario(const Scenario& base, const std::string& gains, double ts) {
  Scenario s = base;
  apply_gain_preset(s, gains);
  s.sim.t_s = ts;
  s.sim.plant = PlantKind::hybrid;
  s.sim.integrator = IntegratorKind::cvode;
  s.controller.type = ControllerType::dtqsmc;
  s.controller.feedforward = Feedforward::consistent;
  return s;
}

CertificatesData run_certificates(const Scenario& base, const CertificatesOptions& o, int jobs, bool progress) {
  const auto start = std::chrono::steady_clock::now();
  CertificatesData out;
  out.options = o;
  if (!o.enabled) return out;
  std::vector<CertificateCell> plan;
  for (const char* g : kGridGainSets) {
    for (double ts : kGridSampleTimes) plan.push_back({g, ts, {}});
  }
  out.planned = plan.size();
  const std::vector<char> finished = run_parallel(
      plan.size(), jobs,
      [&](std::size_t i) {
        CertifyRunOptions ro;
        ro.falsifier.trials = o.trials;
        ro.falsifier.budget = o.budget;
        plan[i].run = run_certify(certificate_scenario(base, plan[i].gains, plan[i].ts), ro);
        return !plan[i].run.interrupted;  // cut short: the cell is not finished
      },
      [&](std::size_t i, std::size_t n) {
        if (progress) {
          std::fprintf(stderr, "[%zu/%zu] certificates %s t_s=%g in %.1f s\n", n, plan.size(), plan[i].gains.c_str(),
                       plan[i].ts, plan[i].run.seconds);
        }
      });
  for (std::size_t i = 0; i < plan.size(); ++i) {
    if (finished[i]) out.cells.push_back(std::move(plan[i]));
  }
  out.interrupted = out.cells.size() < out.planned;
  for (const char* g : kGridGainSets) {
    for (int c = 0; c < kChannelCount; ++c) out.slopes.push_back(band_slopes(out.cells, g, c));
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

std::optional<double> loglog_slope(const std::vector<double>& ts, const std::vector<std::optional<double>>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (std::size_t i = 0; i < ts.size() && i < y.size(); ++i) {
    if (!y[i] || !(*y[i] > 0.0) || !(ts[i] > 0.0)) continue;
    const double x = std::log(ts[i]), v = std::log(*y[i]);
    sx += x;
    sy += v;
    sxx += x * x;
    sxy += x * v;
    ++n;
  }
  if (n < 2) return std::nullopt;
  const double den = n * sxx - sx * sx;
  if (den == 0.0) return std::nullopt;
  return (n * sxy - sx * sy) / den;
}

}  // namespace vtol
