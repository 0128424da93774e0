#pragma once
// Stopping a run cleanly on SIGINT (Ctrl-C) and SIGTERM.
//
// While an InterruptHandler exists, the first SIGINT or SIGTERM only records the signal (and says
// so on stderr); the program polls interrupt_requested() (the load stepping does before every
// Newton iteration), finishes what it is doing and stops, keeping its output. Signals that arrive
// within `coalescing_seconds` of the first are the same request (GNU timeout, batch schedulers and
// mpirun signal the process and its process group, so two arrive together). A signal after that,
// while the first is still pending, ends the process at once with the signal's default action,
// but first replaces the files registered with set_last_words() (summary.json saying
// "interrupted"), so that even a quit at once leaves a status a script can rely on.
#include <signal.h>

#include <string>

namespace mortise {

class InterruptHandler {
 public:
  /// Installs the handlers (remembering the previous ones) and clears any recorded signal and
  /// last words.
  InterruptHandler();
  /// Restores the previous handlers.
  ~InterruptHandler();
  InterruptHandler(const InterruptHandler&) = delete;
  InterruptHandler& operator=(const InterruptHandler&) = delete;
};

/// Keeps the program's SIGINT and SIGTERM handling across a call into a library that changes
/// it: METIS (called by CHOLMOD's and UMFPACK's orderings) traps SIGTERM with signal() while it
/// runs and puts the previous handler back with signal(), whose System V semantics
/// (SA_RESETHAND | SA_NODEFER) made the InterruptHandler's handler one-shot: the second of two
/// SIGTERMs arriving together then ended the process at once, leaving summary.json "running".
/// Restores, when it goes out of scope, the dispositions it found.
class SignalDispositionGuard {
 public:
  SignalDispositionGuard();
  ~SignalDispositionGuard();
  SignalDispositionGuard(const SignalDispositionGuard&) = delete;
  SignalDispositionGuard& operator=(const SignalDispositionGuard&) = delete;

 private:
  struct sigaction int_ {};
  struct sigaction term_ {};
};

/// Signals this close to the first (monotonic clock) are one request.
inline constexpr double coalescing_seconds = 1.0;

/// True once SIGINT or SIGTERM arrived under an InterruptHandler.
bool interrupt_requested();
/// The signal that arrived (SIGINT, SIGTERM), 0 when none.
int interrupt_signal();
/// "SIGINT", "SIGTERM" ("no signal" when none arrived).
const char* interrupt_signal_name();

/// The file the signal handler writes (to "<path>.tmp", renamed over `path`, with
/// async-signal-safe calls only) when a later signal quits the process at once: `bytes` replace
/// whatever was registered before. Called from one thread (the run's); empty `path`: none.
void set_last_words(const std::string& path, const std::string& bytes);

}  // namespace mortise
