#include "core/signals.h"

#include <csignal>

namespace talus {
namespace {

// The one process-wide value the C signal interface allows a handler to set.
volatile std::sig_atomic_t received_signal = 0;

// The handler stays installed: tools such as timeout(1) deliver a signal to the process and then
// to its process group, and a second delivery must not kill the run before its final restart.
extern "C" void record_signal(int signal) {
  received_signal = signal;
}

}  // namespace

void install_interrupt_handlers() {
  std::signal(SIGINT, record_signal);
  std::signal(SIGTERM, record_signal);
}

int pending_signal() {
  return received_signal;
}

const char* signal_name(int signal) {
  if (signal == SIGINT) return "SIGINT";
  if (signal == SIGTERM) return "SIGTERM";
  return "a signal";
}

}  // namespace talus
