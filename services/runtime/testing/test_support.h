// test_support.h — helpers for the server-runtime tests: an EchoService
// implementation, generated TLS certificates, a raw HTTP GET and running
// commands. Test-only; never linked into a service.
#pragma once

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <string>

#include "absl/status/statusor.h"
#include "signmap/testing/v1/echo.grpc.pb.h"

namespace signmap::runtime::test_support {

// Echo answers with the request's message after delay_ms, polling for
// cancellation every 5 ms so a cancelled call stops waiting. Thread safe.
class EchoServiceImpl final : public signmap::testing::v1::EchoService::Service {
 public:
  grpc::Status Echo(grpc::ServerContext* context, const signmap::testing::v1::EchoRequest* request,
                    signmap::testing::v1::EchoResponse* response) override;

  // Calls whose handler ran (tokens rejected earlier do not count).
  int calls() const { return calls_.load(); }

 private:
  std::atomic<int> calls_{0};
};

// A fresh directory under $TMPDIR (or /tmp); the caller removes it.
std::string MakeTempDir();

// Removes `dir` and everything below it.
void RemoveTree(const std::string& dir);

bool WriteFile(const std::string& path, const std::string& content);
std::string ReadFileOrDie(const std::string& path);

// PEM files written by GenerateTestCertificates into one directory: a CA,
// a server certificate for DNS:localhost and IP:127.0.0.1 signed by it, and a
// client certificate signed by it. EC P-256 keys, valid for 1 day.
struct TestCertificates {
  std::string ca_cert;      // path
  std::string server_cert;  // path
  std::string server_key;   // path
  std::string client_cert;  // path
  std::string client_key;   // path
};

// Runs `openssl` via std::system in `dir`. INTERNAL when openssl fails.
absl::StatusOr<TestCertificates> GenerateTestCertificates(const std::string& dir);

// GET http://127.0.0.1:<port><path> over a plain socket (HTTP/1.0); returns
// the body of a 200 response, UNAVAILABLE / INTERNAL otherwise.
absl::StatusOr<std::string> HttpGet(int port, const std::string& path);

struct CommandResult {
  int exit_code = -1;  // the process's exit status, or -1 when killed/failed
  std::string output;  // stdout and stderr interleaved
};

// Runs `command` with /bin/sh, capturing stdout and stderr.
CommandResult RunCommand(const std::string& command);

// A plaintext channel to 127.0.0.1:<port>.
std::shared_ptr<grpc::Channel> LocalChannel(int port);

}  // namespace signmap::runtime::test_support
