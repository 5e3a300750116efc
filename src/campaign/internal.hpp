#pragma once
// Internal to the campaign layer. Shared by the reader, the runs and the rows: the FNV-1a
// hash (a campaign's fingerprint, a row's checksum) and the models of a disturbance axis
// value. For the drivers (threads and MPI): the runs.csv appender, the progress bar, and
// the preparation of the output directory.
#include <cmath>
#include <optional>
#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "vtolverify/campaign/campaign.hpp"
#include "vtolverify/io/files.hpp"

namespace vtol::detail {

namespace fs = std::filesystem;

inline std::uint64_t fnv1a(const std::string& s, std::uint64_t h = 0xcbf29ce484222325ULL) {
  for (unsigned char ch : s) {
    h ^= ch;
    h *= 0x100000001b3ULL;
  }
  return h;
}

/// The model of each channel named by a disturbance axis value (reader.cpp); throws
/// CampaignError for an unknown model or channel.
std::array<std::string, kChannelCount> disturbance_models(const std::string& spec);

// A run cut short by SIGINT/SIGTERM (its flight or its CVODE reference) is not a result:
// it is never written to runs.csv, and a restart runs it again.
// A number in runs.csv and the cell tables: the shortest round trip, empty where there is none.
inline std::string csv_number(double v) { return std::isfinite(v) ? format_double(v) : ""; }
inline std::string csv_number(const std::optional<double>& v) { return v ? csv_number(*v) : ""; }

inline bool is_result(const RunRow& r) { return r.status != "interrupted" && r.reference_status != "interrupted"; }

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

// An exclusive lock on DIR/.vtolverify.lock (flock) for as long as a campaign runs in DIR:
// a second campaign started on the same --out is refused instead of interleaving its
// rewrite of runs.csv with the first one's appends. The kernel drops the lock when the
// process ends, however it ends, so a killed campaign never leaves DIR locked.
class DirLock {
 public:
  DirLock() = default;
  ~DirLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;
  void acquire(const fs::path& dir);

 private:
  int fd_ = -1;
};

/// Creates DIR, locks it (`lock`, held by the caller until the campaign ends), checks that
/// it holds this campaign or none, checks the free space, keeps the complete rows of
/// runs.csv (rewriting it without a torn tail) and returns the run indices still to do.
std::vector<long> prepare_campaign_dir(const Campaign& c, const fs::path& dir, long& already_done, DirLock& lock);

/// The end of a campaign run (threads or MPI rank 0): the aggregates and campaign.md (no
/// figures after a signal), then the outcome's completeness, signal, figures and wall time.
void close_campaign(const Campaign& c, const fs::path& dir, const CampaignOptions& opts,
                    std::chrono::steady_clock::time_point wall0, CampaignOutcome& out);

}  // namespace vtol::detail
