#include "voidwave/common/interrupt.hpp"

#include <atomic>
#include <csignal>

namespace voidwave {
namespace {
// Lock-free, so storing it from a signal handler is async-signal-safe.
std::atomic<int> received{0};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void on_signal(int signal) { received.store(signal, std::memory_order_relaxed); }
}  // namespace

void install_interrupt_handlers() {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;  // a second signal takes the default action: stop now
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool interrupted() { return received.load(std::memory_order_relaxed) != 0; }
int interrupt_signal() { return received.load(std::memory_order_relaxed); }

const char* interrupt_signal_name() {
  switch (interrupt_signal()) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    default:
      return "";
  }
}

void clear_interrupt() { received.store(0, std::memory_order_relaxed); }
void request_interrupt(int signal) { received.store(signal, std::memory_order_relaxed); }

}  // namespace voidwave
