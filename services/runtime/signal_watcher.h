// signal_watcher.h — turns SIGTERM/SIGINT into a callback on a normal thread.
//
// A signal handler may only call async-signal-safe functions, so it cannot
// shut a gRPC server down. SignalWatcher installs a handler that writes the
// signal number to a self-pipe; its own thread reads the pipe and runs the
// callback, where Shutdown(), logging and locks are fine:
//
//   auto watcher = SignalWatcher::Start({SIGTERM, SIGINT},
//                                       [&](int) { host.Shutdown(); });
//   host.Wait();
//
// Signal dispositions are process-wide, so at most one SignalWatcher exists
// at a time (the pipe's write end is the one process global this needs).
#pragma once

#include <signal.h>

#include <functional>
#include <memory>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"

namespace signmap::runtime {

class SignalWatcher {
 public:
  // Installs handlers for `signals` and starts the watcher thread, which
  // calls `on_signal(signal_number)` once per delivered signal (a second
  // SIGTERM calls it again). FAILED_PRECONDITION when another watcher is
  // alive, INTERNAL when pipe() or sigaction() fails.
  static absl::StatusOr<std::unique_ptr<SignalWatcher>> Start(
      std::vector<int> signals, std::function<void(int signal_number)> on_signal);

  // Restores the previous handlers and joins the thread. Must not be called
  // from inside `on_signal`.
  ~SignalWatcher();

  SignalWatcher(const SignalWatcher&) = delete;
  SignalWatcher& operator=(const SignalWatcher&) = delete;

 private:
  SignalWatcher(std::vector<int> signals, std::vector<struct sigaction> previous, int read_fd,
                int write_fd, std::function<void(int)> on_signal);
  void Run();

  std::vector<int> signals_;
  std::vector<struct sigaction> previous_;
  int read_fd_;
  int write_fd_;
  std::function<void(int)> on_signal_;
  std::thread thread_;
};

}  // namespace signmap::runtime
