#include "vtolverify/rendering/report.hpp"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "rendering/report_json.hpp"
#include "rendering/sections.hpp"
#include "vtolverify/io/files.hpp"
#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/output/document.hpp"

namespace vtol {

std::vector<FigureResult> render_report_figures(const ReportData& d, const std::filesystem::path& dir, int jobs) {
  const std::vector<Figure> figs = report_figures(d);
  const std::filesystem::path fdir = dir / "figures";
  std::filesystem::create_directories(fdir);
  const std::string gnuplot = find_gnuplot();
  std::vector<FigureResult> out(figs.size());
  std::atomic<std::size_t> next{0};
  std::mutex mu;
  std::string error;  // the first write failure (disk full, ...): rethrown after the join
  auto worker = [&] {
    for (std::size_t i = next++; i < figs.size(); i = next++) {
      const Figure& f = figs[i];
      if (stop_requested()) {
        out[i] = FigureResult{f.section, f.name, f.caption, false, "not drawn: interrupted", f.width, f.height, f.embed, {}};
        continue;
      }
      try {
        out[i] = render_figure(f, fdir, gnuplot);
      } catch (const std::exception& e) {
        const std::lock_guard<std::mutex> lock(mu);
        if (error.empty()) error = e.what();
        next.store(figs.size());
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, jobs); ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  if (!error.empty()) throw std::runtime_error(error);
  return out;
}

void write_report(const ReportData& d, const std::vector<Finding>& fs, const std::filesystem::path& dir,
                  const std::vector<FigureResult>& figs) {
  std::vector<Table> tables;
  const Document doc = build_document(d, fs, tables, figs, dir);
  for (const Table& t : tables) write_file_atomic(dir / (t.name + ".csv"), render_csv(t));
  write_file_atomic(dir / "report.json", report_json(d, fs).dump(2) + "\n");
  write_file_atomic(dir / "report.md", render_md(doc));
  write_file_atomic(dir / "report.html", render_html(doc, "vtolverify verification report"));
}

}  // namespace vtol
