// A run asked to stop by its scheduler: Slurm sends SIGTERM at the time limit (then SIGKILL
// after its grace time), mpirun and srun forward SIGTERM and SIGINT to every rank; SIGUSR1 is
// the batch script's time-limit warning (cluster/ca-precompute.slurm), which may reach the
// ranks too (`scancel --batch` signals the shell's children). With the
// handler installed, the signal only sets a flag; the stages look at it between receivers and
// throw Stopped, so the results kept so far (precompute/checkpoint.h) stay on disk and the
// tool exits with a message instead of dying half-way.
#pragma once

#include <stdexcept>
#include <string>

namespace ca {

// The run stopped on request; what() names the signal.
class Stopped : public std::runtime_error {
 public:
  explicit Stopped(int signal);
  int signal() const { return signal_; }

 private:
  int signal_;
};

// Installs the flag-setting handler for SIGTERM, SIGINT and SIGUSR1 (idempotent).
void catch_stop_signals();

// The signal received since catch_stop_signals(), 0 if none. Async-signal-safe to set,
// cheap to read from any thread.
int stop_signal_received();

// Throws Stopped if a stop signal was received.
void throw_if_stop_requested();

// For tests: forgets a received signal.
void clear_stop_signal();

}  // namespace ca
