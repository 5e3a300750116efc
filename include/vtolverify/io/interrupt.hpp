#pragma once
// Cooperative interruption by SIGINT or SIGTERM.
//
// The first signal only sets a flag: the simulator checks it once per sample and stops
// with status `interrupted`; `report` and `campaign` stop handing out work, keep what
// finished, write their outputs marked incomplete and exit 128 + signal number. A second
// SIGINT or SIGTERM ends the process at once (_exit, same status); files already written
// are whole because every output is renamed into place or appended a row at a time.
namespace vtol {

/// Installs the handlers (the executable's main does this; library users may not want it),
/// and ignores SIGXFSZ so that a write over a file size limit fails with EFBIG instead.
void install_interrupt_handlers();

/// Whether a stop was requested (a signal arrived, or request_stop was called).
bool stop_requested() noexcept;

/// The signal that requested the stop (SIGINT for request_stop with no valid signal), 0 if none.
int stop_signal() noexcept;

/// Requests a stop as the first signal would (tests; `sig` is reported by stop_signal).
void request_stop(int sig) noexcept;

/// Clears a requested stop (tests).
void clear_stop() noexcept;

/// Exit status of a run stopped by `sig`: 128 + sig (130 for SIGINT, 143 for SIGTERM).
inline int interrupted_exit_status(int sig) noexcept { return 128 + sig; }

}  // namespace vtol
