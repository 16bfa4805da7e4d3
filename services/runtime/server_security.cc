#include "services/runtime/server_security.h"

#include <grpc/grpc.h>
#include <grpc/grpc_security.h>
#include <grpc/slice.h>
#include <grpcpp/security/auth_metadata_processor.h>

#include <fstream>
#include <sstream>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace signmap::runtime {
namespace {

constexpr absl::string_view kExemptPrefixes[] = {
    "/grpc.health.v1.Health/",
    "/grpc.reflection.v1alpha.ServerReflection/",
    "/grpc.reflection.v1.ServerReflection/",
};

// Constant-time equality so response timing does not reveal token prefixes.
bool ConstantTimeEquals(absl::string_view a, absl::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

absl::StatusOr<std::string> ReadFile(const std::string& field, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(field, ": cannot read \"", path, "\""));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

// The C++ processor used with TLS credentials. Non-blocking: the check is a
// few string compares, so it runs inline on the transport thread.
class TokenProcessor final : public grpc::AuthMetadataProcessor {
 public:
  explicit TokenProcessor(std::shared_ptr<const BearerTokenAuthenticator> auth)
      : auth_(std::move(auth)) {}

  bool IsBlocking() const override { return false; }

  grpc::Status Process(const InputMetadata& auth_metadata, grpc::AuthContext* /*context*/,
                       OutputMetadata* consumed_auth_metadata,
                       OutputMetadata* /*response_metadata*/) override {
    absl::string_view path;
    std::optional<absl::string_view> authorization;
    for (const auto& [key, value] : auth_metadata) {
      const absl::string_view k(key.data(), key.size());
      if (k == ":path") path = absl::string_view(value.data(), value.size());
      if (k == "authorization") authorization = absl::string_view(value.data(), value.size());
    }
    grpc::Status status = auth_->Check(path, authorization);
    if (status.ok() && authorization.has_value()) {
      // Handlers never see the token.
      consumed_auth_metadata->emplace("authorization", std::string(*authorization));
    }
    return status;
  }

 private:
  std::shared_ptr<const BearerTokenAuthenticator> auth_;
};

// The same check through the C core API, for plaintext ports.
void ProcessWithCore(void* state, grpc_auth_context* /*context*/, const grpc_metadata* md,
                     size_t num_md, grpc_process_auth_metadata_done_cb cb, void* user_data) {
  const auto& auth = *static_cast<std::shared_ptr<const BearerTokenAuthenticator>*>(state);
  absl::string_view path;
  std::optional<absl::string_view> authorization;
  const grpc_metadata* authorization_md = nullptr;
  for (size_t i = 0; i < num_md; ++i) {
    const absl::string_view key(reinterpret_cast<const char*>(GRPC_SLICE_START_PTR(md[i].key)),
                                GRPC_SLICE_LENGTH(md[i].key));
    const absl::string_view value(reinterpret_cast<const char*>(GRPC_SLICE_START_PTR(md[i].value)),
                                  GRPC_SLICE_LENGTH(md[i].value));
    if (key == ":path") path = value;
    if (key == "authorization") {
      authorization = value;
      authorization_md = &md[i];
    }
  }
  const grpc::Status status = auth->Check(path, authorization);
  if (status.ok()) {
    cb(user_data, authorization_md, authorization_md != nullptr ? 1 : 0, nullptr, 0, GRPC_STATUS_OK,
       nullptr);
  } else {
    cb(user_data, nullptr, 0, nullptr, 0, static_cast<grpc_status_code>(status.error_code()),
       status.error_message().c_str());
  }
}

void DestroyCoreState(void* state) {
  delete static_cast<std::shared_ptr<const BearerTokenAuthenticator>*>(state);
}

// Plaintext credentials that carry an auth metadata processor. The core's
// insecure credentials run the server auth filter like secure ones do; only
// the C++ wrapper refuses processors, so this wraps the core object directly.
class TokenServerCredentials final : public grpc::ServerCredentials {
 public:
  explicit TokenServerCredentials(std::shared_ptr<const BearerTokenAuthenticator> auth)
      : creds_(grpc_insecure_server_credentials_create()) {
    grpc_auth_metadata_processor processor;
    processor.process = &ProcessWithCore;
    processor.destroy = &DestroyCoreState;
    // Owned by the core credentials, which may outlive this wrapper.
    processor.state = new std::shared_ptr<const BearerTokenAuthenticator>(std::move(auth));
    grpc_server_credentials_set_auth_metadata_processor(creds_, processor);
  }
  ~TokenServerCredentials() override { grpc_server_credentials_release(creds_); }

  void SetAuthMetadataProcessor(
      const std::shared_ptr<grpc::AuthMetadataProcessor>& /*processor*/) override {
    // The token processor is fixed at construction; MakeServerCredentials is
    // the only creator and never calls this.
  }

 private:
  int AddPortToServer(const std::string& addr, grpc_server* server) override {
    return grpc_server_add_http2_port(server, addr.c_str(), creds_);
  }

  grpc_server_credentials* creds_;
};

}  // namespace

absl::StatusOr<std::vector<std::string>> LoadTokenFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat("token_file: cannot read \"", path, "\""));
  std::vector<std::string> tokens;
  std::string line;
  while (std::getline(in, line)) {
    const absl::string_view token = absl::StripAsciiWhitespace(line);
    if (token.empty() || token[0] == '#') continue;
    tokens.emplace_back(token);
  }
  if (tokens.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("token_file: \"", path, "\" holds no token"));
  }
  return tokens;
}

BearerTokenAuthenticator::BearerTokenAuthenticator(std::vector<std::string> tokens)
    : tokens_(std::move(tokens)) {}

bool BearerTokenAuthenticator::IsExempt(absl::string_view path) {
  for (absl::string_view prefix : kExemptPrefixes) {
    if (absl::StartsWith(path, prefix)) return true;
  }
  return false;
}

grpc::Status BearerTokenAuthenticator::Check(absl::string_view path,
                                             std::optional<absl::string_view> authorization) const {
  if (IsExempt(path)) return grpc::Status::OK;
  if (!authorization.has_value()) {
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                        "missing \"authorization: Bearer <token>\" metadata");
  }
  constexpr absl::string_view kScheme = "bearer ";
  if (authorization->size() <= kScheme.size() ||
      !absl::EqualsIgnoreCase(authorization->substr(0, kScheme.size()), kScheme)) {
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                        "authorization metadata must be \"Bearer <token>\"");
  }
  const absl::string_view presented =
      absl::StripAsciiWhitespace(authorization->substr(kScheme.size()));
  bool known = false;
  for (const std::string& token : tokens_) known |= ConstantTimeEquals(presented, token);
  if (!known) return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "unknown bearer token");
  return grpc::Status::OK;
}

absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(
    const ServerOptions& options, std::shared_ptr<const BearerTokenAuthenticator> authenticator) {
  if (options.tls_cert_file.empty()) {
    if (authenticator == nullptr) return grpc::InsecureServerCredentials();
    return std::shared_ptr<grpc::ServerCredentials>(
        std::make_shared<TokenServerCredentials>(std::move(authenticator)));
  }
  grpc::SslServerCredentialsOptions ssl;
  grpc::SslServerCredentialsOptions::PemKeyCertPair pair;
  absl::StatusOr<std::string> cert = ReadFile("tls_cert_file", options.tls_cert_file);
  if (!cert.ok()) return cert.status();
  absl::StatusOr<std::string> key = ReadFile("tls_key_file", options.tls_key_file);
  if (!key.ok()) return key.status();
  pair.cert_chain = *std::move(cert);
  pair.private_key = *std::move(key);
  ssl.pem_key_cert_pairs.push_back(std::move(pair));
  if (!options.tls_client_ca_file.empty()) {
    absl::StatusOr<std::string> ca = ReadFile("tls_client_ca_file", options.tls_client_ca_file);
    if (!ca.ok()) return ca.status();
    ssl.pem_root_certs = *std::move(ca);
    ssl.client_certificate_request = GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  } else {
    ssl.client_certificate_request = GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE;
  }
  std::shared_ptr<grpc::ServerCredentials> creds = grpc::SslServerCredentials(ssl);
  if (authenticator != nullptr) {
    creds->SetAuthMetadataProcessor(std::make_shared<TokenProcessor>(std::move(authenticator)));
  }
  return creds;
}

}  // namespace signmap::runtime
