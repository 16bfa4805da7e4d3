#include "services/runtime/service_host.h"

#include <grpc/grpc.h>
#include <grpcpp/ext/proto_server_reflection_plugin.h>

#include "absl/strings/str_cat.h"
#include "grpc/health/v1/health.pb.h"
#include "libs/common/status_macros.h"
#include "services/runtime/server_security.h"

namespace signmap::runtime {
namespace {

gpr_timespec ToGprDeadline(absl::Duration from_now) {
  return gpr_time_add(gpr_now(GPR_CLOCK_MONOTONIC),
                      gpr_time_from_millis(absl::ToInt64Milliseconds(from_now), GPR_TIMESPAN));
}

}  // namespace

ServiceHost::ServiceHost(ServerOptions options, JsonLogger* logger)
    : options_(std::move(options)),
      logger_(logger),
      registry_(std::make_shared<prometheus::Registry>()),
      metrics_(registry_) {}

ServiceHost::~ServiceHost() {
  Shutdown();
  Wait();
  metrics_http_.reset();
}

void ServiceHost::AddService(grpc::Service* service, absl::string_view full_name) {
  services_.emplace_back(service, std::string(full_name));
}

absl::Status ServiceHost::Start() {
  {
    absl::MutexLock lock(&mu_);
    if (state_ != State::kNew) return absl::FailedPreconditionError("ServiceHost already started");
  }
  RETURN_IF_ERROR(options_.Validate());
  ASSIGN_OR_RETURN(const LogLevel level, ParseLogLevel(options_.log_level));
  logger_->set_min_level(level);

  // The default health service is implemented without protobuf descriptors.
  // Touching a symbol of the generated health.pb.cc makes the linker keep it,
  // and its static initializer registers grpc/health/v1/health.proto in the
  // generated pool, which reflection serves to buf curl / grpcurl.
  const google::protobuf::Descriptor* health_descriptor =
      grpc::health::v1::HealthCheckRequest::descriptor();
  if (health_descriptor == nullptr) return absl::InternalError("health descriptors missing");

  std::shared_ptr<const BearerTokenAuthenticator> authenticator;
  if (!options_.token_file.empty()) {
    ASSIGN_OR_RETURN(std::vector<std::string> tokens, LoadTokenFile(options_.token_file));
    authenticator = std::make_shared<BearerTokenAuthenticator>(std::move(tokens));
  }
  ASSIGN_OR_RETURN(std::shared_ptr<grpc::ServerCredentials> credentials,
                   MakeServerCredentials(options_, authenticator));

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();

  grpc::ServerBuilder builder;
  int bound_port = 0;
  builder.AddListeningPort(options_.listen_address, credentials, &bound_port);
  for (const auto& [service, name] : services_) builder.RegisterService(service);
  builder.SetMaxReceiveMessageSize(static_cast<int>(options_.max_message_bytes));
  builder.SetMaxSendMessageSize(static_cast<int>(options_.max_message_bytes));
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS,
                             static_cast<int>(options_.keepalive_min_client_ping_interval_ms));
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MAX_PING_STRIKES, options_.max_ping_strikes);
  // Without this the server treats any ping on a connection with no active
  // call as abuse (it then expects at most one ping per 2 hours).
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS,
                             static_cast<int>(options_.keepalive_time_ms));
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS,
                             static_cast<int>(options_.keepalive_timeout_ms));
  // gRPC sets SO_REUSEPORT by default, so a second server on the same port
  // would start "successfully" and steal half the connections.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> creators;
  creators.push_back(metrics_.NewInterceptorFactory());
  builder.experimental().SetInterceptorCreators(std::move(creators));

  if (!options_.metrics_address.empty()) {
    ASSIGN_OR_RETURN(metrics_http_, MetricsHttpServer::Start(options_.metrics_address, registry_));
  }
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (server == nullptr || bound_port == 0) {
    metrics_http_.reset();
    return absl::UnavailableError(
        absl::StrCat("listen_address: cannot serve on \"", options_.listen_address, "\""));
  }
  grpc::HealthCheckServiceInterface* health = server->GetHealthCheckService();
  health->SetServingStatus("", true);
  for (const auto& [service, name] : services_) health->SetServingStatus(name, true);

  {
    absl::MutexLock lock(&mu_);
    server_ = std::move(server);
    port_ = bound_port;
    state_ = State::kRunning;
  }
  std::string names;
  for (const auto& [service, name] : services_)
    absl::StrAppend(&names, names.empty() ? "" : ",", name);
  logger_->Info("serving", {{"address", options_.listen_address},
                            {"port", absl::StrCat(bound_port)},
                            {"services", names},
                            {"tls", options_.tls_cert_file.empty()        ? "off"
                                    : options_.tls_client_ca_file.empty() ? "tls"
                                                                          : "mtls"},
                            {"tokens", authenticator != nullptr ? "required" : "off"},
                            {"metrics_port", absl::StrCat(metrics_port())}});
  return absl::OkStatus();
}

int ServiceHost::metrics_port() const {
  return metrics_http_ != nullptr ? metrics_http_->port() : 0;
}

void ServiceHost::SetServing(absl::string_view service_name, bool serving) {
  absl::MutexLock lock(&mu_);
  if (state_ != State::kRunning) return;
  server_->GetHealthCheckService()->SetServingStatus(std::string(service_name), serving);
}

void ServiceHost::Shutdown() { Shutdown(absl::Milliseconds(options_.shutdown_grace_ms)); }

void ServiceHost::Shutdown(absl::Duration grace) {
  grpc::Server* server = nullptr;
  {
    absl::MutexLock lock(&mu_);
    if (state_ != State::kRunning) return;
    state_ = State::kShutDown;
    server = server_.get();
    // Health first, so Watch streams and load balancers see NOT_SERVING
    // before the listener closes. The health service then ignores later
    // SetServingStatus calls.
    server->GetHealthCheckService()->Shutdown();
  }
  logger_->Info("shutting down", {{"grace_ms", absl::StrCat(absl::ToInt64Milliseconds(grace))}});
  // Stops accepting calls, lets in-flight ones finish until the deadline,
  // then cancels the rest; returns when all handlers have returned.
  server->Shutdown(ToGprDeadline(grace));
  logger_->Info("shut down");
}

void ServiceHost::Wait() {
  grpc::Server* server = nullptr;
  {
    absl::MutexLock lock(&mu_);
    if (state_ == State::kNew) return;
    server = server_.get();
  }
  server->Wait();
}

}  // namespace signmap::runtime
