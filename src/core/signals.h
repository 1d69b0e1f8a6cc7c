/// \brief SIGINT and SIGTERM: the handler only records the signal; the run loop and the
/// interpreter look at it between steps and between commands, write a final restart when one is
/// set up, and stop with an error, so every output is flushed and closed on the way out.
#pragma once

namespace talus {

/// Installs the handlers (the application does, once).
void install_interrupt_handlers();
/// The signal received and not yet handled (SIGINT or SIGTERM), or 0.
int pending_signal();
/// The name of a signal, "SIGINT" or "SIGTERM".
const char* signal_name(int signal);

}  // namespace talus
