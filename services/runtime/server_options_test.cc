#include "services/runtime/server_options.h"

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace signmap::runtime {
namespace {

using ::testing::HasSubstr;

TEST(ServerOptionsTest, DefaultsAreValid) { EXPECT_TRUE(ServerOptions().Validate().ok()); }

TEST(ServerOptionsTest, BadFieldsAreNamed) {
  struct Case {
    std::function<void(ServerOptions&)> mutate;
    std::string field;
  };
  const std::vector<Case> cases = {
      {[](ServerOptions& o) { o.listen_address = ""; }, "listen_address"},
      {[](ServerOptions& o) { o.listen_address = "localhost"; }, "listen_address"},
      {[](ServerOptions& o) { o.listen_address = "127.0.0.1:70000"; }, "listen_address"},
      {[](ServerOptions& o) { o.max_message_bytes = 0; }, "max_message_bytes"},
      {[](ServerOptions& o) { o.max_message_bytes = int64_t{1} << 31; }, "max_message_bytes"},
      {[](ServerOptions& o) { o.keepalive_min_client_ping_interval_ms = 0; },
       "keepalive_min_client_ping_interval_ms"},
      {[](ServerOptions& o) { o.max_ping_strikes = -1; }, "max_ping_strikes"},
      {[](ServerOptions& o) { o.keepalive_time_ms = 0; }, "keepalive_time_ms"},
      {[](ServerOptions& o) { o.keepalive_timeout_ms = -5; }, "keepalive_timeout_ms"},
      {[](ServerOptions& o) { o.tls_cert_file = "/etc/hostname"; }, "tls_key_file"},
      {[](ServerOptions& o) { o.tls_client_ca_file = "/etc/hostname"; }, "tls_client_ca_file"},
      {[](ServerOptions& o) {
         o.tls_cert_file = "/nonexistent/cert.pem";
         o.tls_key_file = "/etc/hostname";
       },
       "tls_cert_file"},
      {[](ServerOptions& o) { o.token_file = "/nonexistent/tokens"; }, "token_file"},
      {[](ServerOptions& o) { o.metrics_address = "9090"; }, "metrics_address"},
      {[](ServerOptions& o) { o.shutdown_grace_ms = -1; }, "shutdown_grace_ms"},
      {[](ServerOptions& o) { o.log_level = "loud"; }, "log_level"},
  };
  for (const Case& c : cases) {
    ServerOptions options;
    c.mutate(options);
    const absl::Status status = options.Validate();
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << c.field;
    EXPECT_THAT(status.message(), HasSubstr(c.field));
  }
}

TEST(ServerOptionsTest, FlagsAndEnvironmentFillOptions) {
  ServerOptions options;
  FlagSet flags("server", "");
  RegisterServerFlags(&flags, &options);
  const char* argv[] = {"server", "--listen_address=127.0.0.1:0", "--max_message_bytes", "1048576"};
  const std::map<std::string, std::string> env = {{"SIGNMAP_MAX_MESSAGE_BYTES", "2048"},
                                                  {"SIGNMAP_SHUTDOWN_GRACE_MS", "1500"},
                                                  {"SIGNMAP_METRICS_ADDRESS", "127.0.0.1:0"}};
  ASSERT_TRUE(flags
                  .Parse(4, argv,
                         [&](const std::string& name) -> std::optional<std::string> {
                           auto it = env.find(name);
                           if (it == env.end()) return std::nullopt;
                           return it->second;
                         })
                  .ok());
  EXPECT_EQ(options.listen_address, "127.0.0.1:0");
  EXPECT_EQ(options.max_message_bytes, 1048576);  // flag beats env
  EXPECT_EQ(options.shutdown_grace_ms, 1500);     // env beats default
  EXPECT_EQ(options.metrics_address, "127.0.0.1:0");
  EXPECT_EQ(options.keepalive_time_ms, 60000);  // default
  EXPECT_TRUE(options.Validate().ok());
  EXPECT_THAT(flags.Usage(), HasSubstr("SIGNMAP_TLS_CLIENT_CA_FILE"));
}

TEST(ServerOptionsTest, BadFlagValueIsReported) {
  ServerOptions options;
  FlagSet flags("server", "");
  RegisterServerFlags(&flags, &options);
  const char* argv[] = {"server", "--shutdown_grace_ms=soon"};
  const absl::Status status =
      flags.Parse(2, argv, [](const std::string&) { return std::optional<std::string>(); });
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("--shutdown_grace_ms"));
}

}  // namespace
}  // namespace signmap::runtime
