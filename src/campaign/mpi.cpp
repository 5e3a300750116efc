// The campaign over MPI ranks. Only the main thread of each rank calls MPI
// (MPI_THREAD_FUNNELED); worker threads hand finished rows to it through a queue.
#include "vtolverify/campaign/campaign.hpp"

#ifdef VTOLVERIFY_HAVE_MPI

#include <mpi.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "campaign/internal.hpp"
#include "vtolverify/io/interrupt.hpp"

namespace vtol {

namespace fs = std::filesystem;

namespace {

constexpr int kTagRow = 1;   // a finished row (chars)
constexpr int kTagDone = 2;  // a rank has sent all its rows (one int: 0 ok, 1 failed)

void check_mpi(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

// MPI from construction (MPI_Init_thread, MPI_THREAD_FUNNELED) to destruction (MPI_Finalize).
class MpiSession {
 public:
  MpiSession() {
    int provided = 0;
    check_mpi(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
    if (provided < MPI_THREAD_FUNNELED) {
      MPI_Finalize();
      throw std::runtime_error("MPI: this MPI library does not provide MPI_THREAD_FUNNELED");
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  ~MpiSession() { MPI_Finalize(); }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }

 private:
  int rank_ = 0, size_ = 1;
};

// Rank 0 prepares and locks DIR; everyone learns the pending runs (or that preparation failed).
std::vector<long> share_pending(const Campaign& c, const fs::path& dir, int rank, long& already,
                                detail::DirLock& dir_lock) {
  std::vector<long> pending;
  std::string error;
  long count = 0;  // -1: bad input (another campaign in DIR); -2: DIR cannot be written
  if (rank == 0) {
    try {
      pending = detail::prepare_campaign_dir(c, dir, already, dir_lock);
      count = static_cast<long>(pending.size());
    } catch (const CampaignError& e) {
      error = e.what();
      count = -1;
    } catch (const std::exception& e) {
      error = e.what();
      count = -2;
    }
  }
  MPI_Bcast(&count, 1, MPI_LONG, 0, MPI_COMM_WORLD);
  if (count < 0) {
    if (rank != 0) error = "rank 0 could not prepare the output directory";
    if (count == -1) throw CampaignError(error);
    throw std::runtime_error(error);
  }
  pending.resize(static_cast<std::size_t>(count));
  if (count > 0) MPI_Bcast(pending.data(), static_cast<int>(count), MPI_LONG, 0, MPI_COMM_WORLD);
  return pending;
}

// This rank's share of the pending runs: pending[i] for i mod size == rank.
std::vector<long> runs_of_rank(const std::vector<long>& pending, int rank, int size) {
  std::vector<long> mine;
  for (std::size_t i = 0; i < pending.size(); ++i) {
    if (static_cast<int>(i % static_cast<std::size_t>(size)) == rank) mine.push_back(pending[i]);
  }
  return mine;
}

// Workers: compute this rank's runs and queue the rows for the main thread. On destruction
// (also on any exception in the main thread) they stop taking runs and are joined.
class Workers {
 public:
  Workers(const Campaign& c, std::vector<long> runs, int jobs) : c_(c), runs_(std::move(runs)) {
    running_.store(jobs);
    try {
      for (int j = 0; j < jobs; ++j) pool_.emplace_back([this] { work(); });
    } catch (...) {
      stop_and_join();
      throw;
    }
  }
  ~Workers() { stop_and_join(); }
  Workers(const Workers&) = delete;
  Workers& operator=(const Workers&) = delete;

  // The next queued row, waiting for one; nullopt once the queue is empty and every worker
  // has finished.
  std::optional<std::string> wait_pop() {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [&] { return !queue_.empty() || running_.load() == 0; });
    if (queue_.empty() && running_.load() == 0) return std::nullopt;
    std::string row = std::move(queue_.front());
    queue_.pop_front();
    return row;
  }

  // The next queued row without waiting; nullopt when none is queued.
  std::optional<std::string> try_pop() {
    const std::lock_guard<std::mutex> lock(mu_);
    if (queue_.empty()) return std::nullopt;
    std::string row = std::move(queue_.front());
    queue_.pop_front();
    return row;
  }

  // Every worker has finished and every row has been taken.
  bool finished() {
    const std::lock_guard<std::mutex> lock(mu_);
    return running_.load() == 0 && queue_.empty();
  }

  // Waits at most `d` for a row to be queued.
  void wait_for_row(std::chrono::milliseconds d) {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait_for(lock, d, [&] { return !queue_.empty(); });
  }

  // Joins the workers; then error() is the first exception a worker met ("" if none).
  void join() {
    for (std::thread& t : pool_) t.join();
  }
  const std::string& error() const { return error_; }

 private:
  void work() {
    while (!stop_requested()) {
      const std::size_t i = next_.fetch_add(1);
      if (i >= runs_.size()) break;
      try {
        const RunRow r = execute_run(c_, runs_[i]);
        if (!detail::is_result(r)) break;  // interrupted: not recorded
        std::string row = format_run_row(r);
        const std::lock_guard<std::mutex> lock(mu_);
        queue_.push_back(std::move(row));
      } catch (const std::exception& e) {
        const std::lock_guard<std::mutex> lock(mu_);
        if (error_.empty()) error_ = e.what();
        next_.store(runs_.size());
      }
      cv_.notify_one();
    }
    {
      const std::lock_guard<std::mutex> lock(mu_);  // under the lock: the main thread's wait cannot miss it
      running_.fetch_sub(1);
    }
    cv_.notify_one();
  }

  // Stop handing out runs and join the workers.
  void stop_and_join() {
    next_.store(runs_.size());
    for (std::thread& t : pool_) {
      if (t.joinable()) t.join();
    }
  }

  const Campaign& c_;
  const std::vector<long> runs_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::string> queue_;
  std::atomic<std::size_t> next_{0};
  std::atomic<int> running_{0};
  std::string error_;
  std::vector<std::thread> pool_;
};

// Ranks other than 0: send each row as it is queued; then say done.
void send_rows(Workers& workers) {
  while (auto row = workers.wait_pop()) {
    check_mpi(MPI_Send(row->data(), static_cast<int>(row->size()), MPI_CHAR, 0, kTagRow, MPI_COMM_WORLD), "MPI_Send");
  }
  workers.join();
  int failed = workers.error().empty() ? 0 : 1;
  check_mpi(MPI_Send(&failed, 1, MPI_INT, 0, kTagDone, MPI_COMM_WORLD), "MPI_Send");
  if (failed) throw std::runtime_error(workers.error());
}

// Rank 0's record of a finished row: runs.csv, the outcome's counts and the progress bar.
class Recorder {
 public:
  Recorder(const fs::path& runs_csv, const CampaignOptions& opts, CampaignOutcome& out)
      : appender_(runs_csv), progress_(out.total, out.skipped, opts.progress), out_(out) {}
  void record(const std::string& line) {
    appender_.append(line);
    ++out_.ran;
    if (const auto r = parse_run_row(line)) {
      out_.failed_runs += r->status != "ok";
      out_.samples_simulated += r->samples_logged;
    }
    progress_.tick();
  }

 private:
  detail::RowAppender appender_;
  detail::Progress progress_;
  CampaignOutcome& out_;
};

// The message MPI_Iprobe found: a row from another rank (recorded), or its end (counted).
void receive(const MPI_Status& st, Recorder& recorder, int& ranks_done, bool& remote_failure) {
  if (st.MPI_TAG == kTagRow) {
    int n = 0;
    MPI_Get_count(&st, MPI_CHAR, &n);
    std::string row(static_cast<std::size_t>(n), '\0');
    check_mpi(MPI_Recv(row.data(), n, MPI_CHAR, st.MPI_SOURCE, kTagRow, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
    recorder.record(row);
  } else {
    int failed = 0;
    check_mpi(MPI_Recv(&failed, 1, MPI_INT, st.MPI_SOURCE, kTagDone, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
    remote_failure = remote_failure || failed;
    ++ranks_done;
  }
}

// Rank 0: append its own rows and everyone else's as they arrive, until its workers have
// finished and every other rank is done.
void collect_rows(Workers& workers, const fs::path& runs_csv, const CampaignOptions& opts, int size,
                  CampaignOutcome& out) {
  Recorder recorder(runs_csv, opts, out);
  int ranks_done = 0;
  bool remote_failure = false;
  while (true) {
    while (const auto row = workers.try_pop()) recorder.record(*row);
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (flag) {
      receive(st, recorder, ranks_done, remote_failure);
      continue;
    }
    if (workers.finished() && ranks_done == size - 1) break;
    workers.wait_for_row(std::chrono::milliseconds(2));
  }
  workers.join();
  if (!workers.error().empty()) throw std::runtime_error(workers.error());
  if (remote_failure) throw std::runtime_error("a rank failed; its finished rows are recorded");
}

}  // namespace

bool campaign_mpi_available() { return true; }

CampaignOutcome run_campaign_mpi(const Campaign& c, const std::filesystem::path& dir, const CampaignOptions& opts,
                                 bool& is_root) {
  const MpiSession mpi;
  const int rank = mpi.rank(), size = mpi.size();
  is_root = rank == 0;
  const auto wall0 = std::chrono::steady_clock::now();

  detail::DirLock dir_lock;
  long already = 0;
  const std::vector<long> pending = share_pending(c, dir, rank, already, dir_lock);
  std::vector<long> mine = runs_of_rank(pending, rank, size);
  const int jobs = std::max(1, std::min<int>(opts.jobs > 0 ? opts.jobs : 1, static_cast<int>(std::max<std::size_t>(1, mine.size()))));
  Workers workers(c, std::move(mine), jobs);

  CampaignOutcome out;
  out.total = c.run_count();
  out.skipped = already;
  if (rank != 0) {
    send_rows(workers);
    return out;
  }
  collect_rows(workers, dir / "runs.csv", opts, size, out);
  detail::close_campaign(c, dir, opts, wall0, out);
  return out;
}

}  // namespace vtol

#else  // no MPI in this build

namespace vtol {

bool campaign_mpi_available() { return false; }

CampaignOutcome run_campaign_mpi(const Campaign&, const std::filesystem::path&, const CampaignOptions&, bool& is_root) {
  is_root = true;
  throw CampaignError("--mpi: this vtolverify was built without MPI; configure with -DVTOLVERIFY_MPI=ON "
                      "(Debian: libopenmpi-dev openmpi-bin)");
}

}  // namespace vtol

#endif
