#pragma once
// Graceful stop on SIGINT / SIGTERM for long runs (twofluid today, dem later).
//
// A run loop polls interrupted() at a point where its state is consistent (after a step or
// an output), writes a final checkpoint and its outputs, tells the user how to restart, and
// the command exits with kExitInterrupted (common/error.hpp). Usage:
//
//   install_interrupt_handlers();            // once, in the command (apps/), before the loop
//   for (...) {
//     step();
//     if (interrupted()) { write_checkpoint(); write_outputs(); return stopped; }
//   }
//
// The handler only stores the signal number in a lock-free atomic (async-signal-safe) and
// re-arms the default action (SA_RESETHAND): a second Ctrl-C or SIGTERM kills the process
// at once, which is safe because checkpoints and outputs are written atomically (the
// previous checkpoint stays valid). SIGKILL cannot be caught: restart from the last
// scheduled checkpoint.
namespace voidwave {

// Installs the SIGINT and SIGTERM handlers (again after a signal: re-arms them). Not
// thread-safe against concurrent calls; call it from the main thread.
void install_interrupt_handlers();

// True once SIGINT or SIGTERM arrived after install_interrupt_handlers(). Cheap (one
// relaxed atomic load): poll it every step if convenient.
bool interrupted();

// The signal that arrived (SIGINT or SIGTERM), 0 if none.
int interrupt_signal();

// "SIGINT", "SIGTERM" or "" for messages.
const char* interrupt_signal_name();

// Forgets a received signal (tests; a command that handled it and carries on).
void clear_interrupt();

// Sets the flag as if `signal` had arrived, without a signal (tests of the stop path).
void request_interrupt(int signal);

}  // namespace voidwave
