// grpc_metrics.h — Prometheus metrics for gRPC servers and their /metrics
// HTTP endpoint.
//
// Metric names follow go-grpc-prometheus so existing dashboards work:
//
//   grpc_server_started_total{grpc_service,grpc_method}            counter
//   grpc_server_handled_total{grpc_service,grpc_method,grpc_code}  counter
//   grpc_server_handling_seconds{grpc_service,grpc_method}         histogram [s]
//
// grpc_service is the full proto service name ("signmap.v1.OcrService"),
// grpc_method the RPC name ("ReadSigns"), grpc_code the Go-style code name
// ("OK", "InvalidArgument", "Unauthenticated", ...). Handling time runs from
// the call reaching the server's interceptors to its status being sent.
// Calls the token check rejects never reach the interceptors and are not
// counted.
#pragma once

#include <grpcpp/support/server_interceptor.h>
#include <grpcpp/support/status.h>
#include <prometheus/counter.h>
#include <prometheus/exposer.h>
#include <prometheus/family.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace signmap::runtime {

// "OK", "Canceled", ..., "Unauthenticated" (the names Go's codes package and
// go-grpc-prometheus use); "Code(<n>)" for values outside the enum.
std::string GrpcCodeName(grpc::StatusCode code);

// Owns the gRPC metric families inside a caller-supplied registry. Thread
// safe: prometheus-cpp families lock internally.
class GrpcServerMetrics {
 public:
  // `registry` must not be null; the families are added to it.
  explicit GrpcServerMetrics(std::shared_ptr<prometheus::Registry> registry);

  GrpcServerMetrics(const GrpcServerMetrics&) = delete;
  GrpcServerMetrics& operator=(const GrpcServerMetrics&) = delete;

  // A factory for ServerBuilder::experimental().SetInterceptorCreators().
  // The interceptors it creates point to *this, which must outlive the
  // server.
  std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> NewInterceptorFactory();

  // Recording hooks, called by the interceptor (public for tests).
  // `full_method` is "/package.Service/Method"; `seconds` >= 0.
  void OnStarted(absl::string_view full_method);
  void OnHandled(absl::string_view full_method, grpc::StatusCode code, double seconds);

  const std::shared_ptr<prometheus::Registry>& registry() const { return registry_; }

 private:
  std::shared_ptr<prometheus::Registry> registry_;
  prometheus::Family<prometheus::Counter>& started_;
  prometheus::Family<prometheus::Counter>& handled_;
  prometheus::Family<prometheus::Histogram>& handling_seconds_;
};

// Serves a registry's metrics as Prometheus text at http://<address>/metrics
// (prometheus-cpp's civetweb exposer). Thread safe; stops in the destructor.
class MetricsHttpServer {
 public:
  // Binds `address` ("host:port", port 0 = OS-chosen) and starts serving.
  // UNAVAILABLE when the address cannot be bound.
  static absl::StatusOr<std::unique_ptr<MetricsHttpServer>> Start(
      const std::string& address, std::shared_ptr<prometheus::Registry> registry);

  // The bound TCP port (the real one when 0 was requested).
  int port() const { return port_; }

 private:
  MetricsHttpServer(std::unique_ptr<prometheus::Exposer> exposer, int port)
      : exposer_(std::move(exposer)), port_(port) {}

  std::unique_ptr<prometheus::Exposer> exposer_;
  int port_;
};

}  // namespace signmap::runtime
