#include "services/runtime/server_options.h"

#include <fstream>
#include <limits>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "services/runtime/json_logger.h"

namespace signmap::runtime {
namespace {

// "host:port" with a numeric port in [0, 65535]; host may be "[::]".
absl::Status CheckHostPort(const std::string& field, const std::string& address) {
  const size_t colon = address.rfind(':');
  int port = -1;
  if (colon == std::string::npos || colon == 0 ||
      !absl::SimpleAtoi(address.substr(colon + 1), &port) || port < 0 || port > 65535) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, " must be host:port with port in [0, 65535], got \"", address, "\""));
  }
  return absl::OkStatus();
}

absl::Status CheckRange(const std::string& field, int64_t value, int64_t lo, int64_t hi) {
  if (value < lo || value > hi) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, " must be in [", lo, ", ", hi, "], got ", value));
  }
  return absl::OkStatus();
}

absl::Status CheckReadable(const std::string& field, const std::string& path) {
  if (path.empty()) return absl::OkStatus();
  std::ifstream in(path);
  if (!in) return absl::InvalidArgumentError(absl::StrCat(field, ": cannot read \"", path, "\""));
  return absl::OkStatus();
}

}  // namespace

absl::Status ServerOptions::Validate() const {
  if (listen_address.empty()) return absl::InvalidArgumentError("listen_address is empty");
  if (absl::Status s = CheckHostPort("listen_address", listen_address); !s.ok()) return s;
  if (absl::Status s = CheckRange("max_message_bytes", max_message_bytes, 1,
                                  std::numeric_limits<int32_t>::max());
      !s.ok()) {
    return s;
  }
  if (absl::Status s =
          CheckRange("keepalive_min_client_ping_interval_ms", keepalive_min_client_ping_interval_ms,
                     1, std::numeric_limits<int32_t>::max());
      !s.ok()) {
    return s;
  }
  if (absl::Status s = CheckRange("max_ping_strikes", max_ping_strikes, 0, 1000); !s.ok()) {
    return s;
  }
  if (absl::Status s = CheckRange("keepalive_time_ms", keepalive_time_ms, 1,
                                  std::numeric_limits<int32_t>::max());
      !s.ok()) {
    return s;
  }
  if (absl::Status s = CheckRange("keepalive_timeout_ms", keepalive_timeout_ms, 1,
                                  std::numeric_limits<int32_t>::max());
      !s.ok()) {
    return s;
  }
  if (tls_cert_file.empty() != tls_key_file.empty()) {
    return absl::InvalidArgumentError(
        "tls_cert_file and tls_key_file must be set together (both empty = plaintext)");
  }
  if (!tls_client_ca_file.empty() && tls_cert_file.empty()) {
    return absl::InvalidArgumentError(
        "tls_client_ca_file (mTLS) requires tls_cert_file and tls_key_file");
  }
  if (absl::Status s = CheckReadable("tls_cert_file", tls_cert_file); !s.ok()) return s;
  if (absl::Status s = CheckReadable("tls_key_file", tls_key_file); !s.ok()) return s;
  if (absl::Status s = CheckReadable("tls_client_ca_file", tls_client_ca_file); !s.ok()) return s;
  if (absl::Status s = CheckReadable("token_file", token_file); !s.ok()) return s;
  if (!metrics_address.empty()) {
    if (absl::Status s = CheckHostPort("metrics_address", metrics_address); !s.ok()) return s;
  }
  if (absl::Status s = CheckRange("shutdown_grace_ms", shutdown_grace_ms, 0, 600'000); !s.ok()) {
    return s;
  }
  if (absl::StatusOr<LogLevel> level = ParseLogLevel(log_level); !level.ok()) {
    return level.status();
  }
  return absl::OkStatus();
}

void RegisterServerFlags(FlagSet* flags, ServerOptions* o) {
  flags->AddString("listen_address", &o->listen_address,
                   "gRPC listen address host:port; port 0 = OS-chosen.");
  flags->AddInt64("max_message_bytes", &o->max_message_bytes,
                  "Largest request/response message [bytes].");
  flags->AddInt64("keepalive_min_client_ping_interval_ms",
                  &o->keepalive_min_client_ping_interval_ms,
                  "Shortest accepted interval between client keepalive pings [ms].");
  flags->AddInt("max_ping_strikes", &o->max_ping_strikes,
                "Too-early client pings tolerated before GOAWAY; 0 = unlimited.");
  flags->AddInt64("keepalive_time_ms", &o->keepalive_time_ms,
                  "Interval of the server's own keepalive pings [ms].");
  flags->AddInt64("keepalive_timeout_ms", &o->keepalive_timeout_ms,
                  "Wait for a keepalive ack before closing the connection [ms].");
  flags->AddString("tls_cert_file", &o->tls_cert_file,
                   "PEM server certificate chain; empty = plaintext.");
  flags->AddString("tls_key_file", &o->tls_key_file, "PEM server private key.");
  flags->AddString("tls_client_ca_file", &o->tls_client_ca_file,
                   "PEM CA for client certificates; non-empty = mTLS required.");
  flags->AddString("token_file", &o->token_file,
                   "Accepted bearer tokens, one per line; empty = no token check.");
  flags->AddString("metrics_address", &o->metrics_address,
                   "Prometheus /metrics host:port; port 0 = OS-chosen; empty = off.");
  flags->AddInt64("shutdown_grace_ms", &o->shutdown_grace_ms,
                  "Time in-flight calls get to finish on shutdown [ms].");
  flags->AddString("log_level", &o->log_level, "debug, info, warn or error.");
}

}  // namespace signmap::runtime
