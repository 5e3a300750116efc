#include "vtolverify/io/files.hpp"

#include <fcntl.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <cmath>
#include <fstream>
#include <mutex>
#include <set>
#include <stdexcept>
#include <system_error>

namespace vtol {

std::string format_double(double v) {
  if (v == 0.0) return "0";  // also -0: the sign of a zero carries no information here
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

void write_file_atomic(const std::filesystem::path& path, const std::string& content) {
  namespace fs = std::filesystem;
  // The temporary sits beside the target (same filesystem, so rename(2) is atomic) under a
  // name unique to this process and call: threads writing at once never share one.
  static std::atomic<unsigned long> counter{0};
  std::string tmp_name(1, '.');  // built by appending: GCC 12 warns falsely (-Wrestrict) on "." + string
  tmp_name += path.filename().string();
  tmp_name += ".tmp.";
  tmp_name += std::to_string(::getpid());
  tmp_name += '.';
  tmp_name += std::to_string(counter.fetch_add(1));
  const fs::path tmp = path.parent_path() / tmp_name;
  auto fail = [&](const std::string& what, int err) {
    ::unlink(tmp.c_str());
    throw std::runtime_error(what + " '" + path.string() + "': " + std::strerror(err) +
                             (err == ENOSPC || err == EDQUOT ? " (the disk is full)"
                              : err == EFBIG                 ? " (over the file size limit)"
                                                             : ""));
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    throw std::runtime_error("cannot create '" + tmp.string() + "' (to write '" + path.string() + "'): " + std::strerror(err));
  }
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : ENOSPC;
      ::close(fd);
      fail("cannot write", err);
    }
    done += static_cast<std::size_t>(n);
  }
  // fsync before rename: after a crash the name holds the old file or the whole new one.
  if (::fsync(fd) != 0 && errno != EINVAL) {
    const int err = errno;
    ::close(fd);
    fail("cannot write", err);
  }
  if (::close(fd) != 0) fail("cannot write", errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot rename the temporary file onto", errno);
  record_output(path);
}

namespace {

std::mutex g_record_mutex;
std::vector<std::filesystem::path> g_record;

// `rel` as a path inside OUT: relative, normal, without "..", not a manifest; else empty.
std::filesystem::path inside(const std::string& rel) {
  const std::filesystem::path p = std::filesystem::path(rel).lexically_normal();
  if (rel.empty() || p.is_absolute() || p.empty() || *p.begin() == ".." || *p.begin() == ".") return {};
  if (p.filename().string().rfind(".vtolverify-", 0) == 0) return {};
  return p;
}

}  // namespace

void start_output_record() {
  const std::lock_guard<std::mutex> lock(g_record_mutex);
  g_record.clear();
}

void record_output(const std::filesystem::path& path) {
  const std::lock_guard<std::mutex> lock(g_record_mutex);
  g_record.push_back(path);
}

std::vector<std::filesystem::path> recorded_outputs() {
  const std::lock_guard<std::mutex> lock(g_record_mutex);
  return g_record;
}

std::filesystem::path manifest_path(const std::filesystem::path& out, const std::string& command) {
  return out / (".vtolverify-" + command + ".files");
}

std::vector<std::string> read_manifest(const std::filesystem::path& out, const std::string& command) {
  std::vector<std::string> rel;
  std::ifstream in(manifest_path(out, command));
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) rel.push_back(line);
  }
  return rel;
}

std::vector<std::string> commit_manifest(const std::filesystem::path& out, const std::string& command,
                                         const std::vector<std::string>& extra,
                                         const std::vector<std::string>& supersedes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path root = fs::weakly_canonical(out, ec);
  std::set<std::string> now;  // this run's files, relative to OUT
  for (const fs::path& p : recorded_outputs()) {
    const fs::path rel = fs::weakly_canonical(p, ec).lexically_relative(root);
    if (!inside(rel.string()).empty() && fs::exists(p, ec)) now.insert(inside(rel.string()).string());
  }
  for (const std::string& e : extra) {
    if (!inside(e).empty() && fs::exists(out / inside(e), ec)) now.insert(inside(e).string());
  }
  std::vector<std::string> stale = read_manifest(out, command);
  for (const std::string& other : supersedes) {
    for (const std::string& r : read_manifest(out, other)) stale.push_back(r);
  }
  std::vector<std::string> removed;
  for (const std::string& r : stale) {
    const fs::path rel = inside(r);
    if (rel.empty() || now.count(rel.string()) > 0) continue;
    const fs::path p = out / rel;
    const fs::path up = fs::weakly_canonical(p, ec).lexically_relative(root);  // a symlinked directory leaving OUT
    if (ec || up.empty() || *up.begin() == "..") continue;
    if (!fs::is_regular_file(fs::symlink_status(p, ec)) || !fs::remove(p, ec)) continue;
    removed.push_back(rel.string());
    for (fs::path d = rel.parent_path(); !d.empty(); d = d.parent_path()) {  // emptied directories, up to OUT
      if (!fs::is_empty(out / d, ec) || !fs::remove(out / d, ec)) break;
    }
  }
  for (const std::string& other : supersedes) fs::remove(manifest_path(out, other), ec);
  std::string text;
  for (const std::string& r : now) text += r + "\n";
  write_file_atomic(manifest_path(out, command), text);
  return removed;
}

void check_free_space(const std::filesystem::path& dir, double bytes, const std::string& what) {
  struct statvfs st {};
  if (::statvfs(dir.c_str(), &st) != 0) return;  // unknown: the writes will tell
  const double avail = static_cast<double>(st.f_bavail) * static_cast<double>(st.f_frsize);
  if (avail >= bytes) return;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%.3g MiB free, and %s needs about %.3g MiB", avail / 1048576.0, what.c_str(),
                bytes / 1048576.0);
  throw std::runtime_error("not enough space for the output in '" + dir.string() + "': " + buf);
}

}  // namespace vtol
