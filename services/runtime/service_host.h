// service_host.h — the gRPC server every signmap service main runs.
//
// ServiceHost wraps grpc::Server with what all services share:
//   * health: grpc.health.v1.Health (gRPC's default service), SERVING for ""
//     and for every added service once Start() succeeds, NOT_SERVING from
//     the first moment of Shutdown(); its descriptors are linked in, so
//     reflection clients (buf curl, grpcurl) can call it;
//   * server reflection (grpc.reflection.v1alpha);
//   * Prometheus metrics (grpc_metrics.h) on an HTTP /metrics endpoint;
//   * TLS / mTLS / bearer tokens (server_security.h — health and reflection
//     stay reachable without a token, so probes need no secret);
//   * message-size limits and keepalive settings for robots on WiFi;
//   * graceful shutdown: NOT_SERVING, then grpc::Server::Shutdown(deadline)
//     so in-flight calls may finish within shutdown_grace_ms.
//
// Lifecycle, Cartographer-style and explicit:
//
//   ServiceHost host(options, &log);
//   host.AddService(&ocr, signmap::v1::OcrService::service_full_name());
//   RETURN_IF_ERROR(host.Start());          // port() is now valid
//   ... SignalWatcher calls host.Shutdown() on SIGTERM ...
//   host.Wait();                            // returns after Shutdown()
//
// Thread safety: AddService() and Start() from one thread before serving.
// Shutdown() may be called from any thread, concurrently with Wait(), any
// number of times (only the first has an effect). The destructor shuts down
// if needed and waits.
#pragma once

#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <prometheus/registry.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "services/runtime/grpc_metrics.h"
#include "services/runtime/json_logger.h"
#include "services/runtime/server_options.h"

namespace signmap::runtime {

class ServiceHost {
 public:
  // `options` is validated again by Start(). `logger` must outlive the host.
  ServiceHost(ServerOptions options, JsonLogger* logger);
  ~ServiceHost();

  ServiceHost(const ServiceHost&) = delete;
  ServiceHost& operator=(const ServiceHost&) = delete;

  // Registers `service` (not owned; must outlive the host) under its full
  // proto name, e.g. EchoService::service_full_name(), which is also its
  // health-check name. Only before Start().
  void AddService(grpc::Service* service, absl::string_view full_name);

  // Validates the options, reads certificates and tokens, binds the gRPC
  // and metrics ports and starts serving; also sets the logger's minimum
  // level from options.log_level. Errors: INVALID_ARGUMENT (options),
  // NOT_FOUND (unreadable files), UNAVAILABLE (a port cannot be bound),
  // FAILED_PRECONDITION (called twice).
  absl::Status Start();

  // The bound gRPC port (the OS's choice for port 0); 0 before Start().
  int port() const { return port_; }

  // The bound metrics port; 0 before Start() or with metrics off.
  int metrics_port() const;

  // Marks every service NOT_SERVING and stops accepting calls; in-flight
  // calls get `grace` (default: options.shutdown_grace_ms) before they are
  // cancelled. The first call blocks until the calls are done; later calls,
  // and calls before Start(), return at once. The metrics endpoint keeps
  // serving until the destructor (stopping civetweb can take up to ~2 s).
  void Shutdown();
  void Shutdown(absl::Duration grace);

  // Blocks until Shutdown() has completed. Returns at once before Start().
  void Wait();

  // Registry for the service's own metrics; they appear on /metrics too.
  const std::shared_ptr<prometheus::Registry>& metrics_registry() const { return registry_; }

  // Health status of one service ("" = the whole server). After Start() and
  // before Shutdown() only; later calls are ignored by gRPC.
  void SetServing(absl::string_view service_name, bool serving);

  const ServerOptions& options() const { return options_; }

 private:
  enum class State { kNew, kRunning, kShutDown };

  const ServerOptions options_;
  JsonLogger* const logger_;
  std::vector<std::pair<grpc::Service*, std::string>> services_;
  std::shared_ptr<prometheus::Registry> registry_;
  GrpcServerMetrics metrics_;
  std::unique_ptr<MetricsHttpServer> metrics_http_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;

  mutable absl::Mutex mu_;
  State state_ ABSL_GUARDED_BY(mu_) = State::kNew;
};

}  // namespace signmap::runtime
