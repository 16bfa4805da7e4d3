// ServeUntilSignal: starts the host, writes the port file, serves health
// checks, and returns 0 after SIGTERM; 3 when the host cannot start.
// ParseCommandLine: goes on, or the exit code for --help / a bad flag.
#include "services/runtime/serve.h"

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <optional>
#include <string>
#include <thread>

#include "grpc/health/v1/health.grpc.pb.h"
#include "gtest/gtest.h"
#include "services/runtime/testing/test_support.h"

namespace signmap::runtime {
namespace {

TEST(ServeUntilSignalTest, WritesPortServesAndStopsOnSigterm) {
  const std::string dir = test_support::MakeTempDir();
  const std::string port_file = dir + "/port";
  JsonLogger log("serve_test", LogLevel::kWarn, [](const std::string&) {});
  ServerOptions options;
  options.listen_address = "127.0.0.1:0";
  test_support::EchoServiceImpl echo;
  ServiceHost host(options, &log);
  host.AddService(&echo, signmap::testing::v1::EchoService::service_full_name());
  int code = -1;
  std::thread server([&] { code = ServeUntilSignal(&host, port_file, &log); });
  int port = 0;
  for (int i = 0; i < 200 && port == 0; ++i) {
    std::ifstream in(port_file);
    if (!(in >> port)) port = 0;
    if (port == 0) std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  ASSERT_GT(port, 0);
  EXPECT_EQ(port, host.port());
  auto stub = grpc::health::v1::Health::NewStub(test_support::LocalChannel(port));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  grpc::health::v1::HealthCheckRequest request;
  grpc::health::v1::HealthCheckResponse response;
  ASSERT_TRUE(stub->Check(&context, request, &response).ok());
  EXPECT_EQ(response.status(), grpc::health::v1::HealthCheckResponse::SERVING);
  ::kill(::getpid(), SIGTERM);  // caught by ServeUntilSignal's SignalWatcher
  server.join();
  EXPECT_EQ(code, 0);
  test_support::RemoveTree(dir);
}

TEST(ServeUntilSignalTest, ReturnsThreeWhenTheHostCannotStart) {
  JsonLogger log("serve_test", LogLevel::kError, [](const std::string&) {});
  ServerOptions options;
  options.listen_address = "not an address";
  ServiceHost host(options, &log);
  EXPECT_EQ(ServeUntilSignal(&host, "", &log), 3);
}

TEST(ParseCommandLineTest, GoesOnAfterGoodFlagsAndExitsOnHelpOrBadFlags) {
  // ParseCommandLine reads the process environment, as a main does: the
  // prefix names no variable that is set.
  std::string port_file;
  {
    FlagSet flags("serve_test", "Test.", "SIGNMAP_SERVE_TEST_UNSET_");
    flags.AddString("port_file", &port_file, "Port file.");
    const char* argv[] = {"serve_test", "--port_file=/tmp/p"};
    EXPECT_EQ(ParseCommandLine(&flags, "serve_test", 2, const_cast<char**>(argv)), std::nullopt);
    EXPECT_EQ(port_file, "/tmp/p");
  }
  {
    FlagSet flags("serve_test", "Test.", "SIGNMAP_SERVE_TEST_UNSET_");
    flags.AddString("port_file", &port_file, "Port file.");
    const char* argv[] = {"serve_test", "--help"};
    ::testing::internal::CaptureStdout();
    EXPECT_EQ(ParseCommandLine(&flags, "serve_test", 2, const_cast<char**>(argv)), 0);
    EXPECT_NE(::testing::internal::GetCapturedStdout().find("port_file"), std::string::npos);
  }
  {
    FlagSet flags("serve_test", "Test.", "SIGNMAP_SERVE_TEST_UNSET_");
    const char* argv[] = {"serve_test", "--no_such_flag=1"};
    ::testing::internal::CaptureStderr();
    EXPECT_EQ(ParseCommandLine(&flags, "serve_test", 2, const_cast<char**>(argv)), 1);
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(err.rfind("serve_test: ", 0), 0u) << err;
    EXPECT_NE(err.find("no_such_flag"), std::string::npos) << err;
  }
}

TEST(WritePortFileTest, WritesAtomicallyAndFailsOnBadPath) {
  const std::string dir = test_support::MakeTempDir();
  ASSERT_TRUE(WritePortFile(dir + "/p", 4242));
  EXPECT_EQ(test_support::ReadFileOrDie(dir + "/p"), "4242\n");
  EXPECT_FALSE(WritePortFile(dir + "/missing/p", 1));
  test_support::RemoveTree(dir);
}

}  // namespace
}  // namespace signmap::runtime
