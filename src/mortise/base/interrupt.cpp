#include "mortise/base/interrupt.h"

#include <atomic>
#include <csignal>
#include <ctime>

#include <fcntl.h>
#include <unistd.h>

namespace mortise {
namespace {

std::atomic<int> pending{0};
std::atomic<long long> first_signal_ns{0};  // monotonic time of the first signal
static_assert(std::atomic<int>::is_always_lock_free, "used from a signal handler");
static_assert(std::atomic<long long>::is_always_lock_free, "used from a signal handler");

struct sigaction previous_int {};
struct sigaction previous_term {};

/// The last words: two buffers, the handler reads the one `current` names while the run's
/// thread fills the other and then switches (the handler interrupts that thread, so it never
/// sees a buffer half written).
struct LastWords {
  std::string path, tmp, bytes;
};
LastWords last_words[2];
std::atomic<int> current{-1};  // -1: none

long long monotonic_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);  // async-signal-safe (POSIX)
  return static_cast<long long>(t.tv_sec) * 1000000000LL + t.tv_nsec;
}

void write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n <= 0) return;
    data += n;
    size -= static_cast<std::size_t>(n);
  }
}

void say(const char* message, std::size_t size) {
  write_all(STDERR_FILENO, message, size);
}

/// Writes the registered last words (open, write, close, rename: async-signal-safe).
void write_last_words() {
  const int k = current.load();
  if (k < 0) return;
  const LastWords& w = last_words[k];
  const int fd = ::open(w.tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) return;
  write_all(fd, w.bytes.data(), w.bytes.size());
  if (::close(fd) == 0) ::rename(w.tmp.c_str(), w.path.c_str());
}

extern "C" void record_signal(int signal_number) {
  if (pending.load() != 0) {
    // Signals that come together (a process group signalled at once) are one request.
    if (monotonic_ns() - first_signal_ns.load() < static_cast<long long>(coalescing_seconds * 1e9))
      return;
    // A later one: the user insists. The last words, then the default action (terminate); it
    // is delivered as soon as this handler returns (the signal is blocked while it runs).
    constexpr char message[] = "\nsignal received again: quitting at once\n";
    say(message, sizeof message - 1);
    write_last_words();
    struct sigaction default_action {};
    default_action.sa_handler = SIG_DFL;
    sigemptyset(&default_action.sa_mask);
    sigaction(signal_number, &default_action, nullptr);
    std::raise(signal_number);
    return;
  }
  first_signal_ns.store(monotonic_ns());
  pending.store(signal_number);
  // write(2) is async-signal-safe (stdio is not): say at once that the signal was heard.
  constexpr char message[] =
      "\nsignal received: stopping after the current Newton iteration (send it again to quit at "
      "once)\n";
  say(message, sizeof message - 1);
}

}  // namespace

InterruptHandler::InterruptHandler() {
  pending.store(0);
  current.store(-1);
  struct sigaction action {};
  action.sa_handler = record_signal;
  sigemptyset(&action.sa_mask);
  // Both signals are blocked while either's handler runs: two arriving together are handled one
  // after the other.
  sigaddset(&action.sa_mask, SIGINT);
  sigaddset(&action.sa_mask, SIGTERM);
  action.sa_flags = SA_RESTART;  // file writes in progress are not broken off with EINTR
  sigaction(SIGINT, &action, &previous_int);
  sigaction(SIGTERM, &action, &previous_term);
}

InterruptHandler::~InterruptHandler() {
  sigaction(SIGINT, &previous_int, nullptr);
  sigaction(SIGTERM, &previous_term, nullptr);
  current.store(-1);
}

SignalDispositionGuard::SignalDispositionGuard() {
  sigaction(SIGINT, nullptr, &int_);
  sigaction(SIGTERM, nullptr, &term_);
}

SignalDispositionGuard::~SignalDispositionGuard() {
  sigaction(SIGINT, &int_, nullptr);
  sigaction(SIGTERM, &term_, nullptr);
}

void set_last_words(const std::string& path, const std::string& bytes) {
  if (path.empty()) {
    current.store(-1);
    return;
  }
  const int k = current.load() == 0 ? 1 : 0;  // the buffer the handler does not read
  last_words[k].path = path;
  last_words[k].tmp = path + ".tmp";
  last_words[k].bytes = bytes;
  current.store(k);
}

bool interrupt_requested() {
  return pending.load() != 0;
}

int interrupt_signal() {
  return pending.load();
}

const char* interrupt_signal_name() {
  switch (pending.load()) {
    case 0:
      return "no signal";
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    default:
      return "a signal";
  }
}

}  // namespace mortise
