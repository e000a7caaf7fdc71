// Ctrl-C (SIGINT) and SIGTERM during long work: the handler only records the signal; the
// long loops (`dem`'s shaking, `sweep`'s runs, packing) look at it between chunks, save what
// they have (the trajectory so far, a checkpoint, the sweep's index), say how to resume, and
// the program exits 128 + the signal (130 for SIGINT, 143 for SIGTERM). Saving takes well
// under a second; SIGKILL still stops at once (and the kill tests show it loses nothing
// finished either).
#pragma once

#include <stdexcept>
#include <string>

namespace liquefy::cli {

// Installs the handlers (once, from main).
void install_interrupt_handlers();
// The signal received, 0 if none.
int interrupt_signal();

// Thrown once what could be saved is saved; main maps it to exit 128 + signal.
class Interrupted : public std::runtime_error {
 public:
  Interrupted(int signal, const std::string& what) : std::runtime_error(what), signal_(signal) {}
  [[nodiscard]] int signal() const { return signal_; }

 private:
  int signal_;
};

// "SIGINT", "SIGTERM" or "signal N".
std::string signal_name(int signal);

}  // namespace liquefy::cli
