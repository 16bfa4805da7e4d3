// signmap-health — checks a gRPC server's grpc.health.v1.Health service, for
// docker-compose / Kubernetes healthchecks (no grpc_health_probe on these
// machines). Exit codes follow grpc_health_probe:
//
//   0  SERVING
//   1  bad flags or unreadable certificate files
//   2  connection failed (not connected within --connect_timeout_ms)
//   3  the Check RPC failed (deadline, UNIMPLEMENTED, NOT_FOUND, ...)
//   4  the service is not SERVING
//
// Example:  signmap-health --addr 127.0.0.1:50051 --service signmap.v1.OcrService
// Flags have no environment mirrors: a probe is configured by its command.
#include <grpcpp/grpcpp.h>

#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "grpc/health/v1/health.grpc.pb.h"
#include "services/runtime/flags.h"

namespace {

enum ExitCode { kServing = 0, kBadFlags = 1, kConnectFailed = 2, kRpcFailed = 3, kNotServing = 4 };

struct ProbeOptions {
  std::string addr;                   // host:port of the server
  std::string service;                // "" = the whole server
  int64_t timeout_ms = 1000;          // deadline of the Check RPC [ms]
  int64_t connect_timeout_ms = 1000;  // time allowed to connect [ms]
  bool tls = false;
  std::string ca;           // PEM roots; empty = system roots
  std::string cert;         // PEM client certificate (mTLS)
  std::string key;          // PEM client key (mTLS)
  std::string server_name;  // TLS name override; empty = host of addr
};

bool ReadFile(const std::string& path, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream buffer;
  buffer << in.rdbuf();
  *out = buffer.str();
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  ProbeOptions o;
  signmap::runtime::FlagSet flags("signmap-health", "Checks grpc.health.v1.Health of a server.",
                                  /*env_prefix=*/"");
  flags.AddString("addr", &o.addr, "Server address host:port (required).");
  flags.AddString("service", &o.service, "Service name to check; empty = the whole server.");
  flags.AddInt64("timeout_ms", &o.timeout_ms, "Deadline of the Check RPC [ms].");
  flags.AddInt64("connect_timeout_ms", &o.connect_timeout_ms, "Time allowed to connect [ms].");
  flags.AddBool("tls", &o.tls, "Use TLS.");
  flags.AddString("ca", &o.ca, "PEM CA bundle to verify the server; empty = system roots.");
  flags.AddString("cert", &o.cert, "PEM client certificate for mTLS.");
  flags.AddString("key", &o.key, "PEM client private key for mTLS.");
  flags.AddString("server_name", &o.server_name, "Override the TLS server name to verify.");
  const absl::Status parsed = flags.Parse(argc, argv);
  if (flags.help_requested()) {
    std::cout << flags.Usage();
    return kServing;
  }
  if (!parsed.ok()) {
    std::cerr << "signmap-health: " << parsed.message() << "\n";
    return kBadFlags;
  }
  if (o.addr.empty() || !flags.positional().empty() || o.timeout_ms <= 0 ||
      o.connect_timeout_ms <= 0 || o.cert.empty() != o.key.empty() ||
      (!o.tls && (!o.ca.empty() || !o.cert.empty()))) {
    std::cerr << "signmap-health: need --addr; positive timeouts; --cert with --key; "
                 "--ca/--cert/--key only with --tls\n";
    return kBadFlags;
  }

  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  grpc::ChannelArguments args;
  if (o.tls) {
    grpc::SslCredentialsOptions ssl;
    if ((!o.ca.empty() && !ReadFile(o.ca, &ssl.pem_root_certs)) ||
        (!o.cert.empty() && !ReadFile(o.cert, &ssl.pem_cert_chain)) ||
        (!o.key.empty() && !ReadFile(o.key, &ssl.pem_private_key))) {
      std::cerr << "signmap-health: cannot read --ca, --cert or --key\n";
      return kBadFlags;
    }
    credentials = grpc::SslCredentials(ssl);
    if (!o.server_name.empty()) args.SetSslTargetNameOverride(o.server_name);
  }
  std::shared_ptr<grpc::Channel> channel = grpc::CreateCustomChannel(o.addr, credentials, args);
  const auto now = std::chrono::system_clock::now();
  if (!channel->WaitForConnected(now + std::chrono::milliseconds(o.connect_timeout_ms))) {
    std::cerr << "signmap-health: cannot connect to " << o.addr << " within "
              << o.connect_timeout_ms << " ms\n";
    return kConnectFailed;
  }

  auto stub = grpc::health::v1::Health::NewStub(channel);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(o.timeout_ms));
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(o.service);
  grpc::health::v1::HealthCheckResponse response;
  const grpc::Status status = stub->Check(&context, request, &response);
  if (!status.ok()) {
    std::cerr << "signmap-health: Check failed: code " << status.error_code() << ": "
              << status.error_message() << "\n";
    return kRpcFailed;
  }
  if (response.status() != grpc::health::v1::HealthCheckResponse::SERVING) {
    std::cerr << "signmap-health: " << (o.service.empty() ? "server" : o.service) << " is "
              << grpc::health::v1::HealthCheckResponse::ServingStatus_Name(response.status())
              << "\n";
    return kNotServing;
  }
  std::cout << "status: SERVING\n";
  return kServing;
}
