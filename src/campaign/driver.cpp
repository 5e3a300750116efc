// The campaign driver: output directory, resumption, the thread pool and the progress bar.
#include <fcntl.h>
#include <sys/file.h>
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

#include "campaign/internal.hpp"
#include "analysis/lanes/lanes.hpp"
#include "vtolverify/campaign/campaign.hpp"
#include "vtolverify/campaign/statistics.hpp"
#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/io/files.hpp"

namespace vtol {

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// Creates DIR and locks it; then DIR holds this campaign (campaign.toml, and scenario.toml,
// as given), or is refused for holding another.
void claim_dir(const Campaign& c, const fs::path& dir, detail::DirLock& lock) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    const bool file = fs::exists(dir) && !fs::is_directory(dir);
    throw CampaignError("--out: cannot create directory '" + dir.string() + "': " +
                        (file ? std::string("a file of that name exists") : ec.message()));
  }
  lock.acquire(dir);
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
    // scenario.toml first: campaign.toml marks DIR as this campaign's, so a kill between
    // the two leaves a directory that a restart simply prepares again.
    if (!c.scenario_text.empty()) write_file_atomic(dir / "scenario.toml", c.scenario_text);
    write_file_atomic(copy, c.source_text);  // also the first check that DIR is writable
  }
}

// Resumption: keep every complete row; rewrite the file without a torn tail. Returns the
// run indices recorded.
std::set<long> keep_complete_rows(const Campaign& c, const fs::path& runs_path) {
  std::error_code ec;
  std::vector<RunRow> rows = read_runs(runs_path);
  std::set<long> done;
  for (const RunRow& r : rows) {
    if (r.run >= 0 && r.run < c.run_count()) done.insert(r.run);
  }
  {
    // Only this campaign's rows, each run once (the first row of a run index counts).
    std::string clean = runs_csv_header() + "\n";
    std::set<long> kept;
    for (const RunRow& r : rows) {
      if (r.run >= 0 && r.run < c.run_count() && kept.insert(r.run).second) clean += format_run_row(r) + "\n";
    }
    if (!fs::exists(runs_path, ec) || slurp(runs_path) != clean) write_file_atomic(runs_path, clean);
  }
  return done;
}

// About 1 KiB per runs.csv row, 6 MiB per heat map or distribution figure (PNG, SVG and
// data), and the aggregates: refuse now rather than fail after hours of flights.
void check_space(const Campaign& c, const fs::path& dir, std::size_t pending) {
  const double figures = 6.0 * 1048576.0 * static_cast<double>(std::max<std::size_t>(4, c.varying_axes().size() * c.varying_axes().size()));
  try {
    check_free_space(dir, 1024.0 * static_cast<double>(pending) + figures, "this campaign");
  } catch (const std::runtime_error& e) {
    throw CampaignError(std::string("--out: ") + e.what());
  }
}

}  // namespace

namespace detail {

void DirLock::acquire(const fs::path& dir) {
  const fs::path p = dir / ".vtolverify.lock";
  fd_ = ::open(p.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw CampaignError("--out: cannot write in directory '" + dir.string() + "' (creating " +
                        p.filename().string() + "): " + std::strerror(errno));
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK) {
      throw CampaignError("another vtolverify campaign is running in '" + dir.string() +
                          "'; wait for it to finish (or stop it), or give another --out");
    }
    throw std::runtime_error("cannot lock '" + p.string() + "': " + std::strerror(err));
  }
}

std::vector<long> prepare_campaign_dir(const Campaign& c, const fs::path& dir, long& already_done, DirLock& lock) {
  claim_dir(c, dir, lock);
  const std::set<long> done = keep_complete_rows(c, dir / "runs.csv");
  std::vector<long> pending;
  for (long r = 0; r < c.run_count(); ++r) {
    if (!done.count(r)) pending.push_back(r);
  }
  check_space(c, dir, pending.size());
  already_done = static_cast<long>(done.size());
  return pending;
}

void close_campaign(const Campaign& c, const fs::path& dir, const CampaignOptions& opts,
                    std::chrono::steady_clock::time_point wall0, CampaignOutcome& out) {
  // Interrupted: the aggregates of what finished, marked incomplete, without the figures
  // (gnuplot would take longer than the second an interruption may). A signal during the
  // figures leaves the aggregates whole and the figures cut short.
  const CampaignOutcome fin = finish_campaign(c, dir, opts.figures && !stop_requested());
  out.interrupted_by = stop_signal();
  out.complete = fin.complete;
  out.missing_figures = fin.missing_figures;
  out.figures = fin.figures;
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
}

}  // namespace detail

namespace {

// Threads for the pending runs: opts.jobs (0: all cores), at most one per run.
int thread_count(int requested, std::size_t pending) {
  unsigned hw = std::thread::hardware_concurrency();
  return std::max(1, std::min<int>(requested > 0 ? requested : static_cast<int>(hw ? hw : 1),
                                   static_cast<int>(pending)));
}

// The sequential rule's view of the cells (statistics.hpp): each cell's outcomes by sample,
// from the rows recorded before this start and those recorded since. Used under the
// workers' mutex.
class DecidedCells {
 public:
  DecidedCells(const Campaign& c, const fs::path& runs_path) : test_(target_test(c.success, c.samples)) {
    if (!active()) return;
    cells_.assign(static_cast<std::size_t>(c.cell_count()), CellSequence(c.samples));
    for (const RunRow& r : read_runs(runs_path)) record(r);
  }
  bool active() const { return test_.active && test_.rule != SequentialRule::off; }
  void record(const RunRow& r) {
    if (active() && r.cell >= 0 && r.cell < static_cast<long>(cells_.size())) {
      cells_[static_cast<std::size_t>(r.cell)].record(r.sample, !r.success);
    }
  }
  // Whether run `run`'s cell is decided on its recorded sample prefix.
  bool decided(long run) { return active() && cell_decided(test_, cells_[static_cast<std::size_t>(run / test_.samples)]); }

 private:
  TargetTest test_;
  std::vector<CellSequence> cells_;
};

// A pending run whose cell is already decided is not run: counted, and ticked off.
bool skip_decided(DecidedCells& cells, std::mutex& mu, long run, detail::Progress& progress, CampaignOutcome& out) {
  if (!cells.active()) return false;
  const std::lock_guard<std::mutex> lock(mu);
  if (!cells.decided(run)) return false;
  ++out.not_needed;
  progress.tick();
  return true;
}

// Runs `pending` on the threads, appending each finished row to runs.csv as it finishes and
// skipping the runs of cells the sequential rule has decided; returns whether
// opts.stop_after stopped them (a simulated kill).
bool run_pending(const Campaign& c, const std::vector<long>& pending, const fs::path& runs_path,
                 const CampaignOptions& opts, CampaignOutcome& out) {
  DecidedCells cells(c, runs_path);
  detail::RowAppender appender(runs_path);
  const int jobs = thread_count(opts.jobs, pending.size());
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex mu;
  std::string error;
  detail::Progress progress(out.total, out.skipped, opts.progress);
  // Runs are taken `chunk` at a time: one SIMD vector's worth for the lane simulator.
  const std::size_t chunk = static_cast<std::size_t>(c.lanes > 0 ? c.lanes : detail::widest_lanes());
  try {
    detail::lane_batch(static_cast<int>(chunk));  // refuses, before any flight, a width this CPU lacks
  } catch (const detail::LaneWidthError& e) {
    throw CampaignError(e.what());
  }
  auto worker = [&]() {
    while (!stop.load() && !stop_requested()) {
      const std::size_t i = next.fetch_add(chunk);
      if (i >= pending.size()) break;
      std::vector<long> mine;
      for (std::size_t j = i; j < std::min(pending.size(), i + chunk); ++j) {
        if (!skip_decided(cells, mu, pending[j], progress, out)) mine.push_back(pending[j]);
      }
      if (mine.empty()) continue;
      try {
        const std::vector<RunRow> rows = execute_runs(c, mine);
        const std::lock_guard<std::mutex> lock(mu);
        for (const RunRow& row : rows) {
          if (!detail::is_result(row)) {  // interrupted: not recorded, rerun on restart
            stop.store(true);
            break;
          }
          if (stop.load()) break;  // a simulated kill: nothing more is recorded
          appender.append(format_run_row(row));
          cells.record(row);
          ++out.ran;
          out.failed_runs += row.status != "ok";
          out.samples_simulated += row.samples_logged;
          progress.tick();
          if (opts.stop_after >= 0 && out.ran >= opts.stop_after) stop.store(true);
        }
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
  return opts.stop_after >= 0 && stop.load();
}

}  // namespace

CampaignOutcome run_campaign(const Campaign& c, const fs::path& dir, const CampaignOptions& opts) {
  const auto wall0 = std::chrono::steady_clock::now();
  long already = 0;
  detail::DirLock dir_lock;
  const std::vector<long> pending = detail::prepare_campaign_dir(c, dir, already, dir_lock);
  const fs::path runs_path = dir / "runs.csv";
  CampaignOutcome out;
  out.total = c.run_count();
  out.skipped = already;
  if (!pending.empty() && run_pending(c, pending, runs_path, opts, out)) {
    out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    return out;  // as if killed: no aggregates
  }
  detail::close_campaign(c, dir, opts, wall0, out);
  return out;
}

}  // namespace vtol
