// The campaign over MPI ranks. Only the main thread of each rank calls MPI
// (MPI_THREAD_FUNNELED); worker threads hand finished rows to it through a queue.
#include "vtolverify/campaign/campaign.hpp"

#ifdef VTOLVERIFY_HAVE_MPI

#include <mpi.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include "campaign/internal.hpp"
#include "vtolverify/io/interrupt.hpp"

namespace vtol {

namespace {

constexpr int kTagRow = 1;   // a finished row (chars)
constexpr int kTagDone = 2;  // a rank has sent all its rows (one int: 0 ok, 1 failed)

void check_mpi(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

}  // namespace

bool campaign_mpi_available() { return true; }

CampaignOutcome run_campaign_mpi(const Campaign& c, const std::filesystem::path& dir, const CampaignOptions& opts,
                                 bool& is_root) {
  int provided = 0;
  check_mpi(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  if (provided < MPI_THREAD_FUNNELED) {
    MPI_Finalize();
    throw std::runtime_error("MPI: this MPI library does not provide MPI_THREAD_FUNNELED");
  }
  struct Finalizer {
    ~Finalizer() { MPI_Finalize(); }
  } finalizer;
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  is_root = rank == 0;
  const auto wall0 = std::chrono::steady_clock::now();

  // Rank 0 prepares and locks DIR; everyone learns the pending runs (or that preparation failed).
  detail::DirLock dir_lock;
  std::vector<long> pending;
  long already = 0;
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

  std::vector<long> mine;
  for (std::size_t i = 0; i < pending.size(); ++i) {
    if (static_cast<int>(i % static_cast<std::size_t>(size)) == rank) mine.push_back(pending[i]);
  }

  // Workers: compute this rank's runs and queue the rows for the main thread.
  std::mutex mu;
  std::condition_variable cv;
  std::deque<std::string> queue;
  std::atomic<std::size_t> next{0};
  std::atomic<int> running{0};
  std::string worker_error;
  auto worker = [&]() {
    while (!stop_requested()) {
      const std::size_t i = next.fetch_add(1);
      if (i >= mine.size()) break;
      try {
        const RunRow r = execute_run(c, mine[i]);
        if (!detail::is_result(r)) break;  // interrupted: not recorded
        std::string row = format_run_row(r);
        const std::lock_guard<std::mutex> lock(mu);
        queue.push_back(std::move(row));
      } catch (const std::exception& e) {
        const std::lock_guard<std::mutex> lock(mu);
        if (worker_error.empty()) worker_error = e.what();
        next.store(mine.size());
      }
      cv.notify_one();
    }
    {
      const std::lock_guard<std::mutex> lock(mu);  // under the lock: the main thread's wait cannot miss it
      running.fetch_sub(1);
    }
    cv.notify_one();
  };
  const int jobs = std::max(1, std::min<int>(opts.jobs > 0 ? opts.jobs : 1, static_cast<int>(std::max<std::size_t>(1, mine.size()))));
  running.store(jobs);
  std::vector<std::thread> pool;
  // On any exception below, stop handing out runs and join the workers before unwinding.
  struct Joiner {
    std::vector<std::thread>& pool;
    std::atomic<std::size_t>& next;
    std::size_t end;
    ~Joiner() {
      next.store(end);
      for (std::thread& t : pool) {
        if (t.joinable()) t.join();
      }
    }
  } joiner{pool, next, mine.size()};
  for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);

  CampaignOutcome out;
  out.total = c.run_count();
  out.skipped = already;
  if (rank != 0) {
    // Send each row as it is queued; then say done.
    while (true) {
      std::unique_lock<std::mutex> lock(mu);
      cv.wait(lock, [&] { return !queue.empty() || running.load() == 0; });
      if (queue.empty() && running.load() == 0) break;
      std::string row = std::move(queue.front());
      queue.pop_front();
      lock.unlock();
      check_mpi(MPI_Send(row.data(), static_cast<int>(row.size()), MPI_CHAR, 0, kTagRow, MPI_COMM_WORLD), "MPI_Send");
    }
    for (std::thread& t : pool) t.join();
    int failed = worker_error.empty() ? 0 : 1;
    check_mpi(MPI_Send(&failed, 1, MPI_INT, 0, kTagDone, MPI_COMM_WORLD), "MPI_Send");
    if (failed) throw std::runtime_error(worker_error);
    return out;
  }

  // Rank 0: append its own rows and everyone else's as they arrive.
  detail::RowAppender appender(dir / "runs.csv");
  detail::Progress progress(out.total, out.skipped, opts.progress);
  int ranks_done = 0;
  bool remote_failure = false;
  auto record = [&](const std::string& line) {
    appender.append(line);
    ++out.ran;
    if (const auto r = parse_run_row(line)) {
      out.failed_runs += r->status != "ok";
      out.samples_simulated += r->samples_logged;
    }
    progress.tick();
  };
  while (true) {
    {
      std::unique_lock<std::mutex> lock(mu);
      while (!queue.empty()) {
        std::string row = std::move(queue.front());
        queue.pop_front();
        lock.unlock();
        record(row);
        lock.lock();
      }
    }
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (flag) {
      if (st.MPI_TAG == kTagRow) {
        int n = 0;
        MPI_Get_count(&st, MPI_CHAR, &n);
        std::string row(static_cast<std::size_t>(n), '\0');
        check_mpi(MPI_Recv(row.data(), n, MPI_CHAR, st.MPI_SOURCE, kTagRow, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
        record(row);
      } else {
        int failed = 0;
        check_mpi(MPI_Recv(&failed, 1, MPI_INT, st.MPI_SOURCE, kTagDone, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
        remote_failure = remote_failure || failed;
        ++ranks_done;
      }
      continue;
    }
    bool local_done = false;
    {
      const std::lock_guard<std::mutex> lock(mu);
      local_done = running.load() == 0 && queue.empty();
    }
    if (local_done && ranks_done == size - 1) break;
    std::unique_lock<std::mutex> lock(mu);
    cv.wait_for(lock, std::chrono::milliseconds(2), [&] { return !queue.empty(); });
  }
  for (std::thread& t : pool) t.join();
  if (!worker_error.empty()) throw std::runtime_error(worker_error);
  if (remote_failure) throw std::runtime_error("a rank failed; its finished rows are recorded");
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
