// server_security.h — transport security and bearer-token checks for
// ServiceHost.
//
// Transport: plaintext, TLS (grpc::SslServerCredentials) or mTLS (TLS with
// GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY against a client
// CA), chosen by ServerOptions' tls_* fields.
//
// Tokens: with a token file every call must carry the metadata
// `authorization: Bearer <token>` with one of the listed tokens, otherwise it
// fails with UNAUTHENTICATED before any handler or interceptor runs. The check
// is an auth metadata processor in the transport's auth filter, so it works
// on plaintext too (gRPC's C++ InsecureServerCredentials refuses processors;
// TokenServerCredentials below attaches one through the C core API).
//
// Exempt from the token check, by design: grpc.health.v1.Health and server
// reflection (grpc.reflection.v1alpha and v1). Liveness probes
// (signmap-health, Kubernetes, docker-compose healthchecks) then need no
// secret, and reflection only reveals the schema that is in the repository
// anyway. Deployments that must hide even that use mTLS, which applies to
// every call.
#pragma once

#include <grpcpp/security/server_credentials.h>
#include <grpcpp/support/status.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "services/runtime/server_options.h"

namespace signmap::runtime {

// Reads a token file: one token per line, surrounding whitespace trimmed,
// blank lines and lines starting with '#' skipped. NOT_FOUND when unreadable,
// INVALID_ARGUMENT when it holds no token.
absl::StatusOr<std::vector<std::string>> LoadTokenFile(const std::string& path);

// Decides whether a call may proceed. Immutable after construction, so one
// instance is shared by all transport threads without locking.
class BearerTokenAuthenticator {
 public:
  // `tokens` must not be empty.
  explicit BearerTokenAuthenticator(std::vector<std::string> tokens);

  // True for methods reachable without a token (health and reflection).
  // `path` is the HTTP/2 :path, e.g. "/grpc.health.v1.Health/Check".
  static bool IsExempt(absl::string_view path);

  // OK when `path` is exempt or `authorization` is "Bearer <known token>"
  // (scheme case-insensitive); UNAUTHENTICATED otherwise (missing header,
  // other scheme, unknown token). Tokens are compared in constant time.
  grpc::Status Check(absl::string_view path, std::optional<absl::string_view> authorization) const;

 private:
  std::vector<std::string> tokens_;
};

// Builds the server credentials for `options` (already validated): reads the
// PEM files and attaches `authenticator` when it is non-null. Errors:
// NOT_FOUND for unreadable files.
absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(
    const ServerOptions& options, std::shared_ptr<const BearerTokenAuthenticator> authenticator);

}  // namespace signmap::runtime
