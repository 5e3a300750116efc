#include "vtolverify/io/interrupt.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>

namespace vtol {

namespace {

// -1: no stop; otherwise the signal number. Lock-free, so it may be touched from a signal
// handler.
std::atomic<int> g_stop{-1};
static_assert(std::atomic<int>::is_always_lock_free);

void say(const char* text) noexcept {
  // write(2) is async-signal-safe; a short or failed write of a notice is harmless.
  const ssize_t n = ::write(STDERR_FILENO, text, std::strlen(text));
  (void)n;
}

extern "C" void on_signal(int sig) {
  const int saved_errno = errno;  // the interrupted code may be about to read it
  int expected = -1;
  if (g_stop.compare_exchange_strong(expected, sig)) {
    say("\nvtolverify: interrupted; stopping, keeping every finished result (signal again to quit at once)\n");
    errno = saved_errno;
    return;
  }
  say("\nvtolverify: second signal; quitting at once\n");
  ::_exit(128 + sig);
}

}  // namespace

void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  // SA_RESTART: a write or a wait for gnuplot in progress is resumed, not failed with
  // EINTR; the work notices the flag at its next check (every sample, every figure).
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // Over a file size limit (ulimit -f) a write must fail with EFBIG, which the writers
  // report naming the file, rather than kill the process with SIGXFSZ.
  std::signal(SIGXFSZ, SIG_IGN);
  // A closed stderr pipe (`vtolverify report 2>&1 | tee log`, the tee killed by the same
  // Ctrl-C) must not kill the process while it writes its results: the write fails instead.
  std::signal(SIGPIPE, SIG_IGN);
}

bool stop_requested() noexcept { return g_stop.load(std::memory_order_relaxed) >= 0; }

int stop_signal() noexcept {
  const int s = g_stop.load(std::memory_order_relaxed);
  return s > 0 ? s : 0;  // -1: none
}

void request_stop(int sig) noexcept { g_stop.store(sig > 0 ? sig : SIGINT); }

void clear_stop() noexcept { g_stop.store(-1); }

}  // namespace vtol
