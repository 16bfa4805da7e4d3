// server_options.h — configuration shared by every signmap gRPC server.
//
// ServerOptions is filled only in a service's main.cc (RegisterServerFlags
// binds every field to a flag with an environment mirror, e.g.
// --max_message_bytes / SIGNMAP_MAX_MESSAGE_BYTES) and then checked with
// Validate() before ServiceHost::Start().
#pragma once

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "services/runtime/flags.h"

namespace signmap::runtime {

struct ServerOptions {
  // gRPC listen address "host:port". Port 0 lets the OS choose; the chosen
  // port is reported by ServiceHost::port(). "0.0.0.0" serves every
  // interface (containers); tests use "127.0.0.1:0".
  std::string listen_address = "0.0.0.0:50051";

  // Largest request and response message [bytes], both directions. gRPC's
  // default receive limit is 4 MiB, below a raw 1080p frame (6.2 MB), so the
  // default allows 16 MiB. Range [1, 2^31 - 1].
  int64_t max_message_bytes = 16 * 1024 * 1024;

  // Shortest interval between client pings the server accepts [ms] when no
  // data flows (GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS). Robots
  // on WiFi ping every ~1 s to notice dead links, so accept 1 s pings; gRPC's
  // default (5 min) answers them with GOAWAY "too_many_pings". Idle
  // connections may ping too (GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS = 1).
  int64_t keepalive_min_client_ping_interval_ms = 1000;

  // Pings arriving faster than the interval above tolerated before GOAWAY
  // (GRPC_ARG_HTTP2_MAX_PING_STRIKES); 0 = unlimited. Timer jitter can make
  // a 1 s client ping arrive a little early, hence a few strikes of slack.
  int max_ping_strikes = 3;

  // The server's own keepalive ping interval [ms] (GRPC_ARG_KEEPALIVE_TIME_MS)
  // and how long it waits for the ack before closing [ms]
  // (GRPC_ARG_KEEPALIVE_TIMEOUT_MS). Detects robots that vanished without
  // closing TCP.
  int64_t keepalive_time_ms = 60'000;
  int64_t keepalive_timeout_ms = 20'000;

  // TLS: PEM server certificate chain and private key files. Both empty =
  // plaintext; both or neither must be set.
  std::string tls_cert_file;
  std::string tls_key_file;

  // PEM CA bundle for mTLS. Non-empty = every client must present a
  // certificate signed by it (requires TLS). Empty = no client certificates.
  std::string tls_client_ca_file;

  // File of accepted bearer tokens, one per line (blank lines and lines
  // starting with '#' ignored). Non-empty = every call except
  // grpc.health.v1.Health and server reflection needs
  // `authorization: Bearer <token>`. Empty = no token check.
  std::string token_file;

  // Prometheus /metrics HTTP address "host:port"; port 0 = OS-chosen
  // (ServiceHost::metrics_port()); empty = no metrics endpoint.
  std::string metrics_address;

  // How long Shutdown() lets in-flight calls finish before cancelling them
  // [ms]. Below docker-compose's 10 s stop timeout so the process exits on its
  // own. Range [0, 600000].
  int64_t shutdown_grace_ms = 5000;

  // Minimum log level: debug, info, warn or error.
  std::string log_level = "info";

  // Checks every field; INVALID_ARGUMENT naming the first bad field (by its
  // flag name). Also checks that the named files are readable.
  absl::Status Validate() const;
};

// Binds every ServerOptions field to a flag of the same name on `flags`
// (defaults = the current values of `*options`). `options` must outlive
// flags->Parse().
void RegisterServerFlags(FlagSet* flags, ServerOptions* options);

}  // namespace signmap::runtime
