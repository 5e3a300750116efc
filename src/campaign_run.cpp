// The campaign driver: output directory, resumption, the thread pool and the progress bar.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "vtolverify/campaign.hpp"
#include "vtolverify/output.hpp"

namespace vtol {

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// Appends whole lines to runs.csv with one write(2) each (O_APPEND): a kill between
// rows leaves complete rows; a kill within a write leaves at most one torn line, which
// the checksum and the missing newline reject on reading.
class RowAppender {
 public:
  explicit RowAppender(const fs::path& p) : path_(p) {
    fd_ = ::open(p.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error("cannot open '" + p.string() + "' for appending: " + std::strerror(errno));
  }
  ~RowAppender() {
    if (fd_ >= 0) ::close(fd_);
  }
  RowAppender(const RowAppender&) = delete;
  RowAppender& operator=(const RowAppender&) = delete;
  void append(const std::string& line) {
    const std::string text = line + "\n";
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) throw std::runtime_error("cannot append to '" + path_.string() + "': " + std::strerror(errno));
      done += static_cast<std::size_t>(n);
    }
  }

 private:
  fs::path path_;
  int fd_ = -1;
};

class Progress {
 public:
  Progress(long total, long already, bool enabled)
      : total_(total), done_(already), start_done_(already), enabled_(enabled), tty_(::isatty(2) == 1),
        t0_(std::chrono::steady_clock::now()) {}
  void tick() {
    ++done_;
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    const bool last = done_ == total_;
    if (!last && now - last_print_ < std::chrono::milliseconds(tty_ ? 200 : 5000)) return;
    last_print_ = now;
    const double el = std::chrono::duration<double>(now - t0_).count();
    const double rate = el > 0 ? static_cast<double>(done_ - start_done_) / el : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total_ - done_) / rate : 0.0;
    constexpr int kWidth = 30;
    const int filled = total_ > 0 ? static_cast<int>(kWidth * done_ / total_) : kWidth;
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(kWidth, '.');
    std::fprintf(stderr, "%s[%s] %ld/%ld runs  %.1f runs/s  %.0f s left%s", tty_ ? "\r" : "", bar.c_str(), done_, total_,
                 rate, eta, tty_ && !last ? "" : "\n");
    std::fflush(stderr);
  }

 private:
  long total_, done_, start_done_;
  bool enabled_, tty_;
  std::chrono::steady_clock::time_point t0_, last_print_{};
};

}  // namespace

Campaign load_campaign_dir(const fs::path& dir) {
  const fs::path file = dir / "campaign.toml";
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) {
    throw CampaignError("'" + dir.string() + "' holds no campaign (no campaign.toml); give the --out directory of a campaign");
  }
  const fs::path scen = dir / "scenario.toml";
  return load_campaign(file.string(), fs::is_regular_file(scen, ec) ? scen.string() : "");
}

CampaignOutcome run_campaign(const Campaign& c, const fs::path& dir, const CampaignOptions& opts) {
  const auto wall0 = std::chrono::steady_clock::now();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw std::runtime_error("cannot create output directory '" + dir.string() + "': " +
                             (ec ? ec.message() : std::string("exists and is not a directory")));
  }
  // The campaign (and its base scenario) as given, or the check that DIR holds this one.
  const fs::path copy = dir / "campaign.toml";
  if (fs::exists(copy, ec)) {
    const std::string scen_copy = fs::exists(dir / "scenario.toml", ec) ? slurp(dir / "scenario.toml") : "";
    if (slurp(copy) != c.source_text || scen_copy != c.scenario_text) {
      throw CampaignError("'" + dir.string() + "' holds a different campaign (its campaign.toml" +
                          (c.scenario_text.empty() ? "" : " or scenario.toml") +
                          " differs from this one); give another --out, or remove the directory to start afresh");
    }
  } else {
    write_file_atomic(copy, c.source_text);  // also the first check that DIR is writable
    if (!c.scenario_text.empty()) write_file_atomic(dir / "scenario.toml", c.scenario_text);
  }

  // Resumption: keep every complete row; rewrite the file without a torn tail.
  const fs::path runs_path = dir / "runs.csv";
  std::vector<RunRow> rows = read_runs(runs_path);
  std::set<long> done;
  for (const RunRow& r : rows) {
    if (r.run >= 0 && r.run < c.run_count()) done.insert(r.run);
  }
  {
    std::string clean = runs_csv_header() + "\n";
    for (const RunRow& r : rows) clean += format_run_row(r) + "\n";
    if (!fs::exists(runs_path, ec) || slurp(runs_path) != clean) write_file_atomic(runs_path, clean);
  }
  std::vector<long> pending;
  for (long r = 0; r < c.run_count(); ++r) {
    if (!done.count(r)) pending.push_back(r);
  }

  CampaignOutcome out;
  out.total = c.run_count();
  out.skipped = static_cast<long>(done.size());
  if (!pending.empty()) {
    RowAppender appender(runs_path);
    unsigned hw = std::thread::hardware_concurrency();
    const int jobs = std::max(1, std::min<int>(opts.jobs > 0 ? opts.jobs : static_cast<int>(hw ? hw : 1),
                                               static_cast<int>(pending.size())));
    std::atomic<std::size_t> next{0};
    std::atomic<bool> stop{false};
    std::mutex mu;
    std::string error;
    Progress progress(out.total, out.skipped, opts.progress);
    auto worker = [&]() {
      while (!stop.load()) {
        const std::size_t i = next.fetch_add(1);
        if (i >= pending.size()) break;
        try {
          const RunRow row = execute_run(c, pending[i]);
          const std::lock_guard<std::mutex> lock(mu);
          if (stop.load()) break;  // a simulated kill: nothing more is recorded
          appender.append(format_run_row(row));
          ++out.ran;
          out.failed_runs += row.status != "ok";
          out.samples_simulated += row.samples_logged;
          progress.tick();
          if (opts.stop_after >= 0 && out.ran >= opts.stop_after) stop.store(true);
        } catch (const std::exception& e) {
          const std::lock_guard<std::mutex> lock(mu);
          if (error.empty()) error = e.what();
          stop.store(true);
        }
      }
    };
    std::vector<std::thread> pool;
    for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
    for (std::thread& t : pool) t.join();
    if (!error.empty()) throw std::runtime_error(error);
    if (opts.stop_after >= 0 && stop.load()) {
      out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      return out;  // as if killed: no aggregates
    }
  }
  const CampaignOutcome fin = finish_campaign(c, dir, opts.figures);
  out.complete = fin.complete;
  out.missing_figures = fin.missing_figures;
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

}  // namespace vtol
