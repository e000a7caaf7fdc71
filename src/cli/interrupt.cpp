#include "interrupt.hpp"

#include <signal.h>
#include <atomic>
#include <csignal>

namespace liquefy::cli {
namespace {

// Lock-free, so the handler may set it (async-signal-safe).
std::atomic<int> received{0};
static_assert(std::atomic<int>::is_always_lock_free);

// The handler stays installed: `timeout` and process-group kills deliver a signal twice in
// quick succession, and the save after it takes well under a second (SIGKILL remains for a
// hard stop).
extern "C" void on_signal(int s) { received.store(s); }

}  // namespace

void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // no SA_RESETHAND: see on_signal
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int interrupt_signal() { return received.load(); }

std::string signal_name(int signal) {
  if (signal == SIGINT) return "SIGINT";
  if (signal == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(signal);
}

}  // namespace liquefy::cli
