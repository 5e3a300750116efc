// 5d. The repair: the law derived on the exact ZOH model and gains tuned per t_s (repair.hpp).
#include <algorithm>
#include <string>

#include "vtolverify/output/format.hpp"
#include "rendering/sections.hpp"

namespace vtol {

namespace {

std::string opt4(const std::optional<double>& v) { return v ? fmt(*v, "%.4g") : ""; }

std::string ratio(const std::optional<double>& a, const std::optional<double>& b) {
  return a && b && *b > 0.0 ? fmt(*a / *b, "%.3f") : "";
}

Table flights_table(const RepairData& r) {
  Table t{"repair",
          "Per t_s, gains, design model and channel (DTQSMC, consistent feed-forward, true plant): max|S| of the flight "
          "against the Euler-model band, the sample that sets it (at t_k = t_s it is the first step's transient "
          "t_s beta delta(0) from rest, not the band), the input's saturation share and sign-flip rate, and the "
          "certified band",
          {"t_s [s]", "gains", "design", "channel", "max|S|", "at t_k [s]", "Euler band", "max|S| / Euler band", "saturated",
           "sign flips", "certified", "certified / Euler band", "certificate", "why undecided", "flight"},
          {}};
  for (const RepairCell& c : r.cells) {
    for (int ch = 0; ch < 4; ++ch) {
      const RepairChannel& x = c.ch[static_cast<std::size_t>(ch)];
      t.rows.push_back({ts_str(c.ts), c.gains, to_string(c.design), kChannelNames[ch], fmt(x.max_abs_S, "%.4g"),
                        fmt(x.max_abs_S_t, "%.6g"), opt4(x.euler_band), ratio(x.max_abs_S, x.euler_band), fmt(x.saturation_share, "%.3g"),
                        fmt(x.sign_flip_rate, "%.3g"), opt4(x.certified), ratio(x.certified, x.euler_band),
                        x.certificate_status, x.reason, c.status});
    }
  }
  return t;
}

Table gains_table(const RepairData& r) {
  Table t{"repair_gains",
          "The gains the search chose per t_s and channel (zoh design, band objective, lambda free), beside (84) and (86): "
          "lambda [1/s], k1, k2 [m/s^2 or rad/s^2]",
          {"t_s [s]", "channel", "lambda", "k1", "k2", "(84) lambda, k1, k2", "(86) lambda, k1, k2", "feasible",
           "search's band", "why infeasible"},
          {}};
  const Gains g84 = Gains::paper84(), g86 = Gains::paper86();
  auto triple = [](const Gains& g, int c) {
    return fmt(g.lambda[c], "%g") + ", " + fmt(g.k1[c], "%g") + ", " + fmt(g.k2[c], "%g");
  };
  for (std::size_t i = 0; i < r.tuned.size() && i < std::size(kGridSampleTimes); ++i) {
    for (const ChannelTune& ct : r.tuned[i].channels) {
      t.rows.push_back({ts_str(kGridSampleTimes[i]), kChannelNames[ct.channel], fmt(ct.lambda, "%.6g"),
                        fmt(ct.k1, "%.6g"), fmt(ct.k2, "%.6g"), triple(g84, ct.channel), triple(g86, ct.channel),
                        ct.feasible ? "yes" : "no", ct.feasible ? fmt(ct.objective, "%.4g") : "", ct.reason});
    }
  }
  return t;
}

}  // namespace

void repair_section(DocBuilder& rb) {
  const RepairData& r = rb.d.repair;
  Document& doc = rb.doc;
  doc.h(2, "5d. Repair: the law derived on the exact zero-order-hold model, and gains tuned per t_s", "repair");
  Table flights = flights_table(r), gains = gains_table(r);
  if (!r.options.enabled) {
    doc.p("Not run (disabled).");
    rb.csv_only(flights);
    rb.csv_only(gains);
    return;
  }
  doc.p(md_text(
      "An extension beyond the paper (errata E28): each sliding law derived as the paper derives (33), (57)-(59), but "
      "on the exact zero-order-hold model of the channel's double integrator, where a position advances by t_s e_dot "
      "+ (t_s^2 / 2) e_ddot (controller.design_model = zoh). Flown on the true plant with (84) and (86) at every grid "
      "t_s, beside (84) as the paper designs it, and with gains the search chose for each t_s (tuning.hpp: every "
      "counted condition of check-gains holds, the smallest band the certificate's linear part proves for d, lambda "
      "searched in [lambda_84 / 2, min(2 lambda_84, 1.99 / t_s)], which holds (86)'s). Each "
      "flight's max|S| is over every sample (the flight starts on the surface); the certified band is the full "
      "certificate of section 5c for that design."));
  rb.add(flights);
  rb.add(gains);
  rb.figures_of("repair");
  doc.p(md_text(std::to_string(r.cells.size()) + " of " + std::to_string(r.planned) + " cells, " +
                fmt(r.wall_s, "%.1f") + " s wall time on the report's threads."));
}

}  // namespace vtol
