#include "services/runtime/signal_watcher.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <utility>

#include "absl/strings/str_cat.h"

namespace signmap::runtime {
namespace {

// Write end of the self-pipe for the handler; -1 when no watcher is alive.
// A signal handler can reach nothing but globals, hence this one.
std::atomic<int> g_signal_write_fd{-1};

// Byte the destructor writes to stop the thread; no signal has number 0.
constexpr unsigned char kStopByte = 0;

extern "C" void SignmapSignalHandler(int signal_number) {
  const int saved_errno = errno;
  const int fd = g_signal_write_fd.load();
  if (fd >= 0) {
    const unsigned char byte = static_cast<unsigned char>(signal_number);
    // Non-blocking pipe: if it is full, enough wake-ups are queued already.
    [[maybe_unused]] ssize_t n = write(fd, &byte, 1);
  }
  errno = saved_errno;
}

}  // namespace

absl::StatusOr<std::unique_ptr<SignalWatcher>> SignalWatcher::Start(
    std::vector<int> signals, std::function<void(int)> on_signal) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    return absl::InternalError(absl::StrCat("pipe2: ", std::strerror(errno)));
  }
  fcntl(fds[1], F_SETFL, fcntl(fds[1], F_GETFL) | O_NONBLOCK);
  int expected = -1;
  if (!g_signal_write_fd.compare_exchange_strong(expected, fds[1])) {
    close(fds[0]);
    close(fds[1]);
    return absl::FailedPreconditionError("another SignalWatcher is already running");
  }
  std::vector<struct sigaction> previous(signals.size());
  for (size_t i = 0; i < signals.size(); ++i) {
    struct sigaction action;
    std::memset(&action, 0, sizeof(action));
    action.sa_handler = &SignmapSignalHandler;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART;
    if (sigaction(signals[i], &action, &previous[i]) != 0) {
      const int err = errno;
      for (size_t j = 0; j < i; ++j) sigaction(signals[j], &previous[j], nullptr);
      g_signal_write_fd.store(-1);
      close(fds[0]);
      close(fds[1]);
      return absl::InternalError(absl::StrCat("sigaction(", signals[i], "): ", std::strerror(err)));
    }
  }
  return std::unique_ptr<SignalWatcher>(new SignalWatcher(std::move(signals), std::move(previous),
                                                          fds[0], fds[1], std::move(on_signal)));
}

SignalWatcher::SignalWatcher(std::vector<int> signals, std::vector<struct sigaction> previous,
                             int read_fd, int write_fd, std::function<void(int)> on_signal)
    : signals_(std::move(signals)),
      previous_(std::move(previous)),
      read_fd_(read_fd),
      write_fd_(write_fd),
      on_signal_(std::move(on_signal)) {
  thread_ = std::thread([this] { Run(); });
}

SignalWatcher::~SignalWatcher() {
  for (size_t i = 0; i < signals_.size(); ++i) sigaction(signals_[i], &previous_[i], nullptr);
  g_signal_write_fd.store(-1);
  const unsigned char stop = kStopByte;
  // The pipe is non-blocking; retry until the stop byte is queued.
  while (write(write_fd_, &stop, 1) != 1) {
    if (errno != EINTR && errno != EAGAIN) break;
  }
  thread_.join();
  close(read_fd_);
  close(write_fd_);
}

void SignalWatcher::Run() {
  for (;;) {
    unsigned char byte;
    const ssize_t n = read(read_fd_, &byte, 1);
    if (n < 0 && errno == EINTR) continue;
    if (n != 1 || byte == kStopByte) return;
    on_signal_(static_cast<int>(byte));
  }
}

}  // namespace signmap::runtime
