#include "precompute/stop_signal.h"

#include <atomic>
#include <csignal>
#include <cstring>

namespace ca {

namespace {

// Lock-free, so setting it from a signal handler is safe.
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void on_stop_signal(int signal) { g_signal.store(signal, std::memory_order_relaxed); }

}  // namespace

Stopped::Stopped(int signal)
    : std::runtime_error(std::string("stopped by ") + (signal == SIGTERM ? "SIGTERM"
                                                       : signal == SIGINT
                                                           ? "SIGINT"
                                                           : "signal " + std::to_string(signal))),
      signal_(signal) {}

void catch_stop_signals() {
  struct sigaction action;
  std::memset(&action, 0, sizeof action);
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGUSR1, &action, nullptr);
}

int stop_signal_received() { return g_signal.load(std::memory_order_relaxed); }

void throw_if_stop_requested() {
  if (const int s = stop_signal_received(); s != 0) throw Stopped(s);
}

void clear_stop_signal() { g_signal.store(0, std::memory_order_relaxed); }

}  // namespace ca
