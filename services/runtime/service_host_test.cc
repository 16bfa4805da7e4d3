// ServiceHost end to end on loopback with OS-chosen ports: health,
// reflection (buf curl), /metrics, graceful shutdown, signals, keepalive.
#include "services/runtime/service_host.h"

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <future>
#include <map>
#include <regex>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "gmock/gmock.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "gtest/gtest.h"
#include "services/runtime/signal_watcher.h"
#include "services/runtime/testing/test_support.h"

namespace signmap::runtime {
namespace {

using ::signmap::runtime::test_support::EchoServiceImpl;
using ::signmap::runtime::test_support::LocalChannel;
using ::signmap::testing::v1::EchoRequest;
using ::signmap::testing::v1::EchoResponse;
using ::signmap::testing::v1::EchoService;
using ::testing::HasSubstr;

constexpr char kBuf[] = SIGNMAP_SOURCE_DIR "/node_modules/.bin/buf";

std::chrono::system_clock::time_point In(int ms) {
  return std::chrono::system_clock::now() + std::chrono::milliseconds(ms);
}

class ServiceHostTest : public ::testing::Test {
 protected:
  ServiceHostTest() : log_("runtime_test", LogLevel::kInfo, [](const std::string&) {}) {}

  void StartHost() {
    options_.listen_address = "127.0.0.1:0";
    host_ = std::make_unique<ServiceHost>(options_, &log_);
    host_->AddService(&echo_, EchoService::service_full_name());
    ASSERT_TRUE(host_->Start().ok());
    ASSERT_GT(host_->port(), 0);
  }

  grpc::Status CallEcho(const std::string& message, int delay_ms = 0, int deadline_ms = 5000) {
    auto stub = EchoService::NewStub(LocalChannel(host_->port()));
    grpc::ClientContext context;
    context.set_deadline(In(deadline_ms));
    EchoRequest request;
    request.set_message(message);
    request.set_delay_ms(delay_ms);
    EchoResponse response;
    grpc::Status status = stub->Echo(&context, request, &response);
    if (status.ok()) {
      EXPECT_EQ(response.message(), message);
    }
    return status;
  }

  grpc::health::v1::HealthCheckResponse::ServingStatus Health(const std::string& service) {
    auto stub = grpc::health::v1::Health::NewStub(LocalChannel(host_->port()));
    grpc::ClientContext context;
    context.set_deadline(In(2000));
    grpc::health::v1::HealthCheckRequest request;
    request.set_service(service);
    grpc::health::v1::HealthCheckResponse response;
    const grpc::Status status = stub->Check(&context, request, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return response.status();
  }

  JsonLogger log_;
  ServerOptions options_;
  EchoServiceImpl echo_;
  std::unique_ptr<ServiceHost> host_;
};

TEST_F(ServiceHostTest, HealthIsServingForServerAndService) {
  StartHost();
  EXPECT_EQ(Health(""), grpc::health::v1::HealthCheckResponse::SERVING);
  EXPECT_EQ(Health(EchoService::service_full_name()),
            grpc::health::v1::HealthCheckResponse::SERVING);
  host_->SetServing(EchoService::service_full_name(), false);
  EXPECT_EQ(Health(EchoService::service_full_name()),
            grpc::health::v1::HealthCheckResponse::NOT_SERVING);
  EXPECT_TRUE(CallEcho("hi").ok());
}

TEST_F(ServiceHostTest, StartTwiceAndBadOptionsFail) {
  StartHost();
  EXPECT_EQ(host_->Start().code(), absl::StatusCode::kFailedPrecondition);
  ServerOptions bad;
  bad.max_message_bytes = 0;
  ServiceHost other(bad, &log_);
  const absl::Status status = other.Start();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("max_message_bytes"));
}

TEST_F(ServiceHostTest, PortInUseIsUnavailable) {
  StartHost();
  ServerOptions same = options_;
  same.listen_address = absl::StrCat("127.0.0.1:", host_->port());
  ServiceHost other(same, &log_);
  EXPECT_EQ(other.Start().code(), absl::StatusCode::kUnavailable);
}

TEST_F(ServiceHostTest, ReflectionListsServicesAndHealthViaBufCurl) {
  if (access(kBuf, X_OK) != 0) GTEST_SKIP() << "buf not found at " << kBuf;
  StartHost();
  const std::string base = absl::StrCat("http://127.0.0.1:", host_->port());
  const std::string curl = absl::StrCat(kBuf, " curl --protocol grpc --http2-prior-knowledge ");
  const test_support::CommandResult list =
      test_support::RunCommand(curl + "--list-services " + base);
  ASSERT_EQ(list.exit_code, 0) << list.output;
  EXPECT_THAT(list.output, HasSubstr("signmap.testing.v1.EchoService"));
  EXPECT_THAT(list.output, HasSubstr("grpc.health.v1.Health"));
  EXPECT_THAT(list.output, HasSubstr("grpc.reflection.v1alpha.ServerReflection"));

  const test_support::CommandResult check =
      test_support::RunCommand(curl + "-d '{\"service\":\"signmap.testing.v1.EchoService\"}' " +
                               base + "/grpc.health.v1.Health/Check");
  ASSERT_EQ(check.exit_code, 0) << check.output;
  EXPECT_THAT(check.output, HasSubstr("\"status\": \"SERVING\""));

  const test_support::CommandResult echo = test_support::RunCommand(
      curl + "-d '{\"message\":\"via buf\"}' " + base + "/signmap.testing.v1.EchoService/Echo");
  ASSERT_EQ(echo.exit_code, 0) << echo.output;
  EXPECT_THAT(echo.output, HasSubstr("\"message\": \"via buf\""));
}

struct Sample {
  std::string name;
  std::map<std::string, std::string> labels;
  double value = 0;
};

// Parses Prometheus text exposition: every line is a comment (# HELP / #
// TYPE) or `name{labels} value [timestamp]`; anything else fails the test.
std::vector<Sample> ParseMetrics(const std::string& text) {
  static const std::regex kSample(
      R"(([a-zA-Z_:][a-zA-Z0-9_:]*)(\{(([a-zA-Z_][a-zA-Z0-9_]*="(\\.|[^"\\])*",?)*)\})? )"
      R"(([-+]?[0-9.]+([eE][-+]?[0-9]+)?|[-+]?[Ii]nf|[Nn]a[Nn])( -?[0-9]+)?)");
  static const std::regex kLabel(R"re(([a-zA-Z_][a-zA-Z0-9_]*)="((\\.|[^"\\])*)")re");
  static const std::regex kComment(R"(# (HELP|TYPE) [a-zA-Z_:][a-zA-Z0-9_:]* .*)");
  static const std::regex kType(R"(# TYPE \S+ (counter|gauge|histogram|summary|untyped))");
  std::vector<Sample> samples;
  for (const absl::string_view line : absl::StrSplit(text, '\n', absl::SkipEmpty())) {
    const std::string l(line);
    if (l[0] == '#') {
      EXPECT_TRUE(std::regex_match(l, kComment)) << "bad comment line: " << l;
      if (absl::StartsWith(l, "# TYPE ")) {
        EXPECT_TRUE(std::regex_match(l, kType)) << "bad TYPE line: " << l;
      }
      continue;
    }
    std::smatch m;
    if (!std::regex_match(l, m, kSample)) {
      ADD_FAILURE() << "bad sample line: " << l;
      continue;
    }
    Sample sample;
    sample.name = m[1].str();
    const std::string labels = m[3].str();
    for (auto it = std::sregex_iterator(labels.begin(), labels.end(), kLabel);
         it != std::sregex_iterator(); ++it) {
      sample.labels[(*it)[1].str()] = (*it)[2].str();
    }
    const std::string v = m[6].str();
    if (absl::EndsWithIgnoreCase(v, "inf")) {
      sample.value = v[0] == '-' ? -HUGE_VAL : HUGE_VAL;
    } else if (absl::EqualsIgnoreCase(v, "nan")) {
      sample.value = NAN;
    } else {
      EXPECT_TRUE(absl::SimpleAtod(v, &sample.value)) << "bad value in " << l;
    }
    samples.push_back(std::move(sample));
  }
  return samples;
}

// The value of the one sample with exactly these name and labels; -1 and a
// test failure when there is none.
double Find(const std::vector<Sample>& samples, const std::string& name,
            const std::map<std::string, std::string>& labels) {
  int found = 0;
  double value = -1;
  for (const Sample& s : samples) {
    if (s.name == name && s.labels == labels) {
      ++found;
      value = s.value;
    }
  }
  EXPECT_EQ(found, 1) << name << " with " << labels.size() << " labels";
  return value;
}

TEST_F(ServiceHostTest, MetricsEndpointIsWellFormedAndCountsCalls) {
  options_.metrics_address = "127.0.0.1:0";
  StartHost();
  ASSERT_GT(host_->metrics_port(), 0);
  ASSERT_NE(host_->metrics_port(), host_->port());
  ASSERT_TRUE(CallEcho("one").ok());
  ASSERT_EQ(CallEcho("bad", -1).error_code(), grpc::StatusCode::INVALID_ARGUMENT);

  absl::StatusOr<std::string> body = test_support::HttpGet(host_->metrics_port(), "/metrics");
  ASSERT_TRUE(body.ok()) << body.status();
  EXPECT_THAT(*body, HasSubstr("# TYPE grpc_server_handled_total counter"));
  EXPECT_THAT(*body, HasSubstr("# TYPE grpc_server_handling_seconds histogram"));
  EXPECT_THAT(*body, HasSubstr("# TYPE grpc_server_started_total counter"));
  const std::vector<Sample> samples = ParseMetrics(*body);
  const std::map<std::string, std::string> echo = {
      {"grpc_service", "signmap.testing.v1.EchoService"}, {"grpc_method", "Echo"}};
  auto with = [&](const std::string& key, const std::string& value) {
    std::map<std::string, std::string> labels = echo;
    labels[key] = value;
    return labels;
  };
  EXPECT_EQ(Find(samples, "grpc_server_handled_total", with("grpc_code", "OK")), 1);
  EXPECT_EQ(Find(samples, "grpc_server_handled_total", with("grpc_code", "InvalidArgument")), 1);
  EXPECT_EQ(Find(samples, "grpc_server_started_total", echo), 2);
  EXPECT_EQ(Find(samples, "grpc_server_handling_seconds_count", echo), 2);
  EXPECT_EQ(Find(samples, "grpc_server_handling_seconds_bucket", with("le", "+Inf")), 2);
  EXPECT_GE(Find(samples, "grpc_server_handling_seconds_sum", echo), 0);
  EXPECT_EQ(test_support::HttpGet(host_->metrics_port(), "/nothing").status().code(),
            absl::StatusCode::kInternal);  // 404
}

TEST_F(ServiceHostTest, ShutdownLetsInFlightCallFinish) {
  StartHost();
  std::future<grpc::Status> in_flight =
      std::async(std::launch::async, [this] { return CallEcho("slow", 500); });
  // Wait until the handler runs, then shut down with a 5 s deadline.
  for (int i = 0; i < 200 && echo_.calls() == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(echo_.calls(), 1);
  const auto start = std::chrono::steady_clock::now();
  host_->Shutdown(absl::Seconds(5));
  const auto took = std::chrono::steady_clock::now() - start;
  const grpc::Status status = in_flight.get();
  EXPECT_TRUE(status.ok()) << status.error_code() << " " << status.error_message();
  EXPECT_LT(took, std::chrono::seconds(4));  // returned once the call was done
  host_->Wait();
  // New calls are refused after shutdown.
  EXPECT_FALSE(CallEcho("late", 0, 500).ok());
}

TEST_F(ServiceHostTest, ShutdownDeadlineCancelsLongCalls) {
  StartHost();
  std::future<grpc::Status> in_flight =
      std::async(std::launch::async, [this] { return CallEcho("too slow", 3000); });
  for (int i = 0; i < 200 && echo_.calls() == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const auto start = std::chrono::steady_clock::now();
  host_->Shutdown(absl::Milliseconds(200));
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(2000));
  EXPECT_FALSE(in_flight.get().ok());
}

TEST_F(ServiceHostTest, SigtermShutsDownFromWatcherThread) {
  StartHost();
  absl::StatusOr<std::unique_ptr<SignalWatcher>> watcher =
      SignalWatcher::Start({SIGTERM, SIGINT}, [this](int) { host_->Shutdown(); });
  ASSERT_TRUE(watcher.ok()) << watcher.status();
  EXPECT_EQ(SignalWatcher::Start({SIGTERM}, [](int) {}).status().code(),
            absl::StatusCode::kFailedPrecondition);
  std::future<grpc::Status> in_flight =
      std::async(std::launch::async, [this] { return CallEcho("during sigterm", 300); });
  for (int i = 0; i < 200 && echo_.calls() == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(kill(getpid(), SIGTERM), 0);
  host_->Wait();  // returns only because the watcher called Shutdown()
  EXPECT_TRUE(in_flight.get().ok());
  watcher->reset();  // restores the default SIGTERM disposition
}

// A client pinging every 1 s on an idle connection for ~3 s. Returns true
// when the connection stayed READY the whole time (no GOAWAY).
bool IdleKeepaliveSurvives(int port) {
  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_KEEPALIVE_TIME_MS, 1000);
  args.SetInt(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, 1000);
  args.SetInt(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  args.SetInt(GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA, 0);  // keep pinging while idle
  auto channel = grpc::CreateCustomChannel(absl::StrCat("127.0.0.1:", port),
                                           grpc::InsecureChannelCredentials(), args);
  auto stub = EchoService::NewStub(channel);
  {
    grpc::ClientContext context;
    context.set_deadline(In(2000));
    EchoRequest request;
    EchoResponse response;
    if (!stub->Echo(&context, request, &response).ok()) return false;
  }
  if (channel->GetState(false) != GRPC_CHANNEL_READY) return false;
  // WaitForStateChange returns false when the state stayed READY until the
  // deadline.
  return !channel->WaitForStateChange(GRPC_CHANNEL_READY, In(3500));
}

TEST_F(ServiceHostTest, KeepalivePingsEverySecondAreAccepted) {
  StartHost();
  EXPECT_TRUE(IdleKeepaliveSurvives(host_->port()));
}

TEST_F(ServiceHostTest, KeepaliveTestDetectsStrictServer) {
  // Control: with gRPC's default 5 min minimum interval and 2 strikes the
  // server sends GOAWAY after the 4th ping (~3-4 s), so the check above would
  // catch a runtime that forgot to relax the ping policy.
  options_.keepalive_min_client_ping_interval_ms = 300'000;
  options_.max_ping_strikes = 2;
  StartHost();
  EXPECT_FALSE(IdleKeepaliveSurvives(host_->port()));
}

TEST_F(ServiceHostTest, LargeMessagesUpToTheLimit) {
  options_.max_message_bytes = 8 * 1024 * 1024;
  StartHost();
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(16 * 1024 * 1024);
  args.SetMaxSendMessageSize(16 * 1024 * 1024);
  auto stub = EchoService::NewStub(grpc::CreateCustomChannel(
      absl::StrCat("127.0.0.1:", host_->port()), grpc::InsecureChannelCredentials(), args));
  for (const auto& [size, ok] : {std::pair{6'200'000, true}, std::pair{9'000'000, false}}) {
    grpc::ClientContext context;
    context.set_deadline(In(5000));
    EchoRequest request;
    request.set_message(std::string(size, 'x'));
    EchoResponse response;
    const grpc::Status status = stub->Echo(&context, request, &response);
    EXPECT_EQ(status.ok(), ok) << size << ": " << status.error_message();
    if (!ok) {
      EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
    }
  }
}

}  // namespace
}  // namespace signmap::runtime
