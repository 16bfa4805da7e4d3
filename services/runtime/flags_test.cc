#include "services/runtime/flags.h"

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace signmap::runtime {
namespace {

using ::testing::HasSubstr;

EnvLookup FakeEnv(std::map<std::string, std::string> vars) {
  return [vars](const std::string& name) -> std::optional<std::string> {
    auto it = vars.find(name);
    if (it == vars.end()) return std::nullopt;
    return it->second;
  };
}

absl::Status ParseArgs(FlagSet& flags, std::vector<const char*> args,
                       std::map<std::string, std::string> env = {}) {
  args.insert(args.begin(), "prog");
  return flags.Parse(static_cast<int>(args.size()), args.data(), FakeEnv(std::move(env)));
}

struct Fixture {
  Fixture() : flags("prog", "A test program.") {
    flags.AddInt64("max_message_bytes", &max_message_bytes, "Largest message [bytes].");
    flags.AddString("listen_address", &listen_address, "Where to listen.");
    flags.AddBool("verbose", &verbose, "Talk more.");
    flags.AddDouble("ratio", &ratio, "A ratio in [0, 1].");
    flags.AddInt("workers", &workers, "Worker threads.");
  }
  int64_t max_message_bytes = 100;
  std::string listen_address = "127.0.0.1:0";
  bool verbose = false;
  double ratio = 0.5;
  int workers = 2;
  FlagSet flags;
};

TEST(FlagSetTest, DefaultsStayWithoutFlagsOrEnv) {
  Fixture f;
  ASSERT_TRUE(ParseArgs(f.flags, {}).ok());
  EXPECT_EQ(f.max_message_bytes, 100);
  EXPECT_EQ(f.listen_address, "127.0.0.1:0");
  EXPECT_FALSE(f.verbose);
  EXPECT_FALSE(f.flags.help_requested());
}

TEST(FlagSetTest, EnvironmentBeatsDefault) {
  Fixture f;
  ASSERT_TRUE(
      ParseArgs(f.flags, {}, {{"SIGNMAP_MAX_MESSAGE_BYTES", "2048"}, {"SIGNMAP_VERBOSE", "true"}})
          .ok());
  EXPECT_EQ(f.max_message_bytes, 2048);
  EXPECT_TRUE(f.verbose);
}

TEST(FlagSetTest, FlagBeatsEnvironment) {
  Fixture f;
  ASSERT_TRUE(
      ParseArgs(f.flags, {"--max_message_bytes=4096"}, {{"SIGNMAP_MAX_MESSAGE_BYTES", "2048"}})
          .ok());
  EXPECT_EQ(f.max_message_bytes, 4096);
}

TEST(FlagSetTest, BadEnvironmentIgnoredWhenFlagGiven) {
  Fixture f;
  EXPECT_TRUE(ParseArgs(f.flags, {"--workers", "3"}, {{"SIGNMAP_WORKERS", "many"}}).ok());
  EXPECT_EQ(f.workers, 3);
}

TEST(FlagSetTest, SeparateValueBareBoolAndPositional) {
  Fixture f;
  ASSERT_TRUE(ParseArgs(f.flags, {"--listen_address", "0.0.0.0:1", "--verbose", "input.txt",
                                  "--ratio=0.25", "--", "--not-a-flag"})
                  .ok());
  EXPECT_EQ(f.listen_address, "0.0.0.0:1");
  EXPECT_TRUE(f.verbose);
  EXPECT_DOUBLE_EQ(f.ratio, 0.25);
  EXPECT_THAT(f.flags.positional(), ::testing::ElementsAre("input.txt", "--not-a-flag"));
}

TEST(FlagSetTest, BoolCanBeCleared) {
  Fixture f;
  ASSERT_TRUE(ParseArgs(f.flags, {"--verbose=false"}, {{"SIGNMAP_VERBOSE", "1"}}).ok());
  EXPECT_FALSE(f.verbose);
}

TEST(FlagSetTest, UnknownFlagIsAnError) {
  Fixture f;
  const absl::Status status = ParseArgs(f.flags, {"--max_mesage_bytes=1"});
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("unknown flag --max_mesage_bytes"));
}

TEST(FlagSetTest, BadValuesNameTheFlagOrVariable) {
  {
    Fixture f;
    const absl::Status status = ParseArgs(f.flags, {"--max_message_bytes=12MB"});
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(status.message(), HasSubstr("--max_message_bytes"));
    EXPECT_THAT(status.message(), HasSubstr("12MB"));
  }
  {
    Fixture f;
    const absl::Status status = ParseArgs(f.flags, {}, {{"SIGNMAP_MAX_MESSAGE_BYTES", "x"}});
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(status.message(), HasSubstr("SIGNMAP_MAX_MESSAGE_BYTES"));
  }
  {
    Fixture f;
    EXPECT_FALSE(ParseArgs(f.flags, {"--verbose=maybe"}).ok());
    EXPECT_FALSE(ParseArgs(f.flags, {"--workers=99999999999"}).ok());  // overflows int
    EXPECT_FALSE(ParseArgs(f.flags, {"--ratio=abc"}).ok());
  }
}

TEST(FlagSetTest, MissingValueIsAnError) {
  Fixture f;
  const absl::Status status = ParseArgs(f.flags, {"--listen_address"});
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("needs a value"));
}

TEST(FlagSetTest, HelpListsFlagsWithDefaultsAndEnv) {
  Fixture f;
  ASSERT_TRUE(ParseArgs(f.flags, {"--help", "--whatever"}).ok());
  EXPECT_TRUE(f.flags.help_requested());
  const std::string usage = f.flags.Usage();
  EXPECT_THAT(usage, HasSubstr("--max_message_bytes (int64, default 100, env "
                               "SIGNMAP_MAX_MESSAGE_BYTES)"));
  EXPECT_THAT(usage, HasSubstr("--listen_address (string, default \"127.0.0.1:0\""));
  EXPECT_THAT(usage, HasSubstr("Largest message [bytes]."));
  EXPECT_THAT(usage, HasSubstr("A test program."));
}

TEST(FlagSetTest, EmptyPrefixDisablesEnvironment) {
  int64_t value = 1;
  FlagSet flags("prog", "", /*env_prefix=*/"");
  flags.AddInt64("value", &value, "");
  const char* argv[] = {"prog"};
  ASSERT_TRUE(flags.Parse(1, argv, FakeEnv({{"VALUE", "5"}, {"SIGNMAP_VALUE", "6"}})).ok());
  EXPECT_EQ(value, 1);
  EXPECT_EQ(flags.EnvName("value"), "");
}

}  // namespace
}  // namespace signmap::runtime
