#include "mortise/base/interrupt.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

namespace mortise {
namespace {

TEST(InterruptHandler, FirstSignalIsRecordedNotFatal) {
  {
    const InterruptHandler handler;
    EXPECT_FALSE(interrupt_requested());
    std::raise(SIGINT);  // would end the process without the handler
    EXPECT_TRUE(interrupt_requested());
    EXPECT_EQ(interrupt_signal(), SIGINT);
    EXPECT_EQ(std::string(interrupt_signal_name()), "SIGINT");
  }
  const InterruptHandler again;  // a new handler starts with no signal recorded
  EXPECT_FALSE(interrupt_requested());
  std::raise(SIGTERM);
  EXPECT_EQ(interrupt_signal(), SIGTERM);
  EXPECT_EQ(std::string(interrupt_signal_name()), "SIGTERM");
}

// GNU timeout, batch schedulers and mpirun signal a process and its group together: two signals
// in a row are one request (before: the second ended the process at once, leaving summary.json
// at "running" in about one run of three).
TEST(InterruptHandler, SignalsArrivingTogetherAreOneRequest) {
  EXPECT_EXIT(
      {
        const InterruptHandler handler;
        std::raise(SIGTERM);
        std::raise(SIGTERM);
        std::raise(SIGINT);
        std::_Exit(interrupt_requested() && interrupt_signal() == SIGTERM ? 0 : 1);
      },
      ::testing::ExitedWithCode(0), "");
}

// METIS (CHOLMOD's and UMFPACK's orderings) traps SIGTERM with signal() and puts the previous
// handler back with signal(), whose System V semantics make it one-shot: the second of two
// SIGTERMs together then ended the process (CommandLine.TwoSigtermsTogetherStopCleanlyOnce failed
// in about one run of three). The linear solver keeps the handling across those calls.
TEST(SignalDispositionGuard, KeepsTheHandlingALibraryMadeOneShot) {
  EXPECT_EXIT(
      {
        const InterruptHandler handler;
        {
          const SignalDispositionGuard guard;
          // What gk_sigtrap and gk_siguntrap do: METIS is C, compiled so that signal() has
          // the System V semantics (glibc's sysv_signal; C++'s std::signal is the BSD one).
          const auto previous = ::sysv_signal(SIGTERM, SIG_IGN);
          ::sysv_signal(SIGTERM, previous);
        }
        struct sigaction now {};
        sigaction(SIGTERM, nullptr, &now);
        if (now.sa_flags & (SA_RESETHAND | SA_NODEFER)) std::_Exit(2);
        std::raise(SIGTERM);
        std::raise(SIGTERM);  // one-shot: this one would end the process
        std::_Exit(interrupt_signal() == SIGTERM ? 0 : 1);
      },
      ::testing::ExitedWithCode(0), "");
}

// A signal after the first was given time ends the process at once, with the default action,
// but writes the registered last words first.
TEST(InterruptHandler, ALaterSignalQuitsAtOnceAfterTheLastWords) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("mortise_last_words_" + std::to_string(::getpid()) + ".json");
  std::filesystem::remove(path);
  EXPECT_EXIT(
      {
        const InterruptHandler handler;
        set_last_words(path.string(), "first\n");
        set_last_words(path.string(), "{\"status\": \"interrupted\"}\n");
        std::raise(SIGINT);
        std::this_thread::sleep_for(std::chrono::duration<double>(coalescing_seconds + 0.2));
        std::raise(SIGINT);
        std::_Exit(0);  // not reached
      },
      ::testing::KilledBySignal(SIGINT), "quitting at once");
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "{\"status\": \"interrupted\"}\n");
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  std::filesystem::remove(path);
}

TEST(InterruptHandler, PreviousHandlerIsRestored) {
  struct sigaction before {};
  sigaction(SIGINT, nullptr, &before);
  { const InterruptHandler handler; }
  struct sigaction after {};
  sigaction(SIGINT, nullptr, &after);
  EXPECT_EQ(before.sa_handler, after.sa_handler);
}

}  // namespace
}  // namespace mortise
