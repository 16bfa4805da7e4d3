#include "services/runtime/serve.h"

#include <signal.h>

#include <cstdio>
#include <iostream>

#include "services/runtime/signal_watcher.h"

namespace signmap::runtime {

std::optional<int> ParseCommandLine(FlagSet* flags, const std::string& program, int argc,
                                    char** argv) {
  const absl::Status parsed = flags->Parse(argc, argv);
  if (flags->help_requested()) {
    std::cout << flags->Usage();
    return 0;
  }
  if (!parsed.ok()) {
    std::cerr << program << ": " << parsed.message() << "\n";
    return 1;
  }
  return std::nullopt;
}

bool WritePortFile(const std::string& path, int port) {
  const std::string tmp = path + ".tmp";
  FILE* f = std::fopen(tmp.c_str(), "w");
  if (f == nullptr) return false;
  const bool ok = std::fprintf(f, "%d\n", port) > 0;
  const bool closed = std::fclose(f) == 0;
  return ok && closed && std::rename(tmp.c_str(), path.c_str()) == 0;
}

int ServeUntilSignal(ServiceHost* host, const std::string& port_file, JsonLogger* log) {
  if (absl::Status s = host->Start(); !s.ok()) {
    log->Error("cannot start", {{"error", s.ToString()}});
    return 3;
  }
  if (!port_file.empty() && !WritePortFile(port_file, host->port())) {
    log->Error("cannot write the port file", {{"port_file", port_file}});
    host->Shutdown();
    return 3;
  }
  auto watcher = SignalWatcher::Start({SIGTERM, SIGINT}, [host](int) { host->Shutdown(); });
  if (!watcher.ok()) {
    log->Error("cannot watch signals", {{"error", watcher.status().ToString()}});
    host->Shutdown();
    return 3;
  }
  host->Wait();
  return 0;
}

}  // namespace signmap::runtime
