#include "vtolverify/interrupt.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>

namespace vtol {

namespace {

// -1: no stop; otherwise the signal number (0 for request_stop(0)). Lock-free, so it may
// be touched from a signal handler.
std::atomic<int> g_stop{-1};
static_assert(std::atomic<int>::is_always_lock_free);

void say(const char* text) noexcept {
  // write(2) is async-signal-safe; a short or failed write of a notice is harmless.
  const ssize_t n = ::write(STDERR_FILENO, text, std::strlen(text));
  (void)n;
}

extern "C" void on_signal(int sig) {
  int expected = -1;
  if (g_stop.compare_exchange_strong(expected, sig)) {
    say("\nvtolverify: interrupted; stopping, keeping every finished result (signal again to quit at once)\n");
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
  sa.sa_flags = 0;  // no SA_RESTART: a blocking read or wait returns EINTR and sees the flag
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // Over a file size limit (ulimit -f) a write must fail with EFBIG, which the writers
  // report naming the file, rather than kill the process with SIGXFSZ.
  std::signal(SIGXFSZ, SIG_IGN);
}

bool stop_requested() noexcept { return g_stop.load(std::memory_order_relaxed) >= 0; }

int stop_signal() noexcept {
  const int s = g_stop.load(std::memory_order_relaxed);
  return s > 0 ? s : 0;
}

void request_stop(int sig) noexcept { g_stop.store(sig < 0 ? 0 : sig); }

void clear_stop() noexcept { g_stop.store(-1); }

}  // namespace vtol
