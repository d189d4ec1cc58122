// SIGINT and SIGTERM ask a run to stop cleanly: the time loop finishes its step, writes
// a checkpoint and exits. A second signal acts immediately (default action).
#pragma once
#include <stdexcept>
#include <string>

namespace app {

void install_stop_handlers();
// The signal received since installation, or 0.
int stop_signal();

// Thrown by the time loop after the checkpoint of a requested stop.
struct Interrupted : std::runtime_error {
  Interrupted(int sig, const std::string& msg) : std::runtime_error(msg), signal(sig) {}
  int signal;
};

}  // namespace app
