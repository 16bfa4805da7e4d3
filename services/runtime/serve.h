// serve.h — the tail every service main shares: start the ServiceHost,
// publish the bound port, serve until SIGTERM/SIGINT, shut down gracefully.
//
//   if (std::optional<int> code = rt::ParseCommandLine(&flags, "foo", argc, argv)) return *code;
//   ...
//   rt::ServiceHost host(server_options, &log);
//   host.AddService(&service, Foo::service_full_name());
//   return rt::ServeUntilSignal(&host, port_file, &log);
#pragma once

#include <optional>
#include <string>

#include "services/runtime/flags.h"
#include "services/runtime/json_logger.h"
#include "services/runtime/service_host.h"

namespace signmap::runtime {

// The command-line step every service main shares: parses `argv` into
// `flags`. With --help prints the usage to stdout and returns 0; on a bad
// flag prints "<program>: <error>" to stderr and returns 1 (the exit codes).
// std::nullopt when the service should go on.
std::optional<int> ParseCommandLine(FlagSet* flags, const std::string& program, int argc,
                                    char** argv);

// Writes "<port>\n" to `path` atomically (temp file + rename), so a
// supervisor or a test using port 0 can find the port. False on I/O errors.
bool WritePortFile(const std::string& path, int port);

// Starts `host` (which logs "serving" with the port), writes `port_file` when
// it is non-empty, then blocks until SIGTERM or SIGINT and shuts the host down.
// Returns the process exit code: 0 after a clean shutdown, 3 when the host
// cannot start, the port file cannot be written or signals cannot be
// watched (each logged).
int ServeUntilSignal(ServiceHost* host, const std::string& port_file, JsonLogger* log);

}  // namespace signmap::runtime
