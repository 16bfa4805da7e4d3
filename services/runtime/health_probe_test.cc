// Runs the built signmap-health binary against an in-process server and
// checks its exit codes.
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/runtime/service_host.h"
#include "services/runtime/testing/test_support.h"

namespace signmap::runtime {
namespace {

using ::signmap::runtime::test_support::EchoServiceImpl;
using ::signmap::runtime::test_support::RunCommand;
using ::signmap::testing::v1::EchoService;

constexpr char kProbe[] = SIGNMAP_HEALTH_PROBE;

// A loopback port that nothing listens on: bind port 0, read it, close.
int UnusedPort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
  socklen_t len = sizeof(addr);
  getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  close(fd);
  return ntohs(addr.sin_port);
}

class HealthProbeTest : public ::testing::Test {
 protected:
  HealthProbeTest() : log_("probe_test", LogLevel::kInfo, [](const std::string&) {}) {}

  void StartHost(ServerOptions options = {}) {
    options.listen_address = "127.0.0.1:0";
    host_ = std::make_unique<ServiceHost>(options, &log_);
    host_->AddService(&echo_, EchoService::service_full_name());
    ASSERT_TRUE(host_->Start().ok());
  }

  test_support::CommandResult Probe(const std::string& args) {
    return RunCommand(absl::StrCat(kProbe, " ", args));
  }
  std::string Addr() const { return absl::StrCat("--addr 127.0.0.1:", host_->port()); }

  JsonLogger log_;
  EchoServiceImpl echo_;
  std::unique_ptr<ServiceHost> host_;
};

TEST_F(HealthProbeTest, ServingIsZero) {
  StartHost();
  test_support::CommandResult r = Probe(Addr());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  r = Probe(Addr() + " --service signmap.testing.v1.EchoService --timeout_ms 2000");
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST_F(HealthProbeTest, BadFlagsAreOne) {
  EXPECT_EQ(Probe("").exit_code, 1);
  EXPECT_EQ(Probe("--addr 127.0.0.1:1 --bogus").exit_code, 1);
  EXPECT_EQ(Probe("--addr 127.0.0.1:1 --timeout_ms soon").exit_code, 1);
  EXPECT_EQ(Probe("--addr 127.0.0.1:1 --tls --ca /nonexistent.pem").exit_code, 1);
  EXPECT_EQ(Probe("--help").exit_code, 0);
}

TEST_F(HealthProbeTest, NoServerIsTwo) {
  const test_support::CommandResult r =
      Probe(absl::StrCat("--addr 127.0.0.1:", UnusedPort(), " --connect_timeout_ms 300"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

TEST_F(HealthProbeTest, UnknownServiceIsThree) {
  StartHost();
  const test_support::CommandResult r = Probe(Addr() + " --service no.such.Service");
  EXPECT_EQ(r.exit_code, 3) << r.output;
}

TEST_F(HealthProbeTest, NotServingIsFour) {
  StartHost();
  host_->SetServing(EchoService::service_full_name(), false);
  const test_support::CommandResult r = Probe(Addr() + " --service signmap.testing.v1.EchoService");
  EXPECT_EQ(r.exit_code, 4) << r.output;
  EXPECT_THAT(r.output, ::testing::HasSubstr("NOT_SERVING"));
}

TEST_F(HealthProbeTest, MutualTls) {
  const std::string dir = test_support::MakeTempDir();
  absl::StatusOr<test_support::TestCertificates> certs =
      test_support::GenerateTestCertificates(dir);
  ASSERT_TRUE(certs.ok()) << certs.status();
  ServerOptions options;
  options.tls_cert_file = certs->server_cert;
  options.tls_key_file = certs->server_key;
  options.tls_client_ca_file = certs->ca_cert;
  StartHost(options);
  const std::string tls = absl::StrCat(" --tls --ca ", certs->ca_cert);
  test_support::CommandResult r = Probe(
      absl::StrCat(Addr(), tls, " --cert ", certs->client_cert, " --key ", certs->client_key));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  r = Probe(Addr() + tls + " --connect_timeout_ms 500");  // no client certificate
  EXPECT_EQ(r.exit_code, 2) << r.output;
  test_support::RemoveTree(dir);
}

}  // namespace
}  // namespace signmap::runtime
