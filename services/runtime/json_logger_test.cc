#include "services/runtime/json_logger.h"

#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_split.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace signmap::runtime {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;

TEST(JsonLoggerTest, FormatsOneObjectPerLine) {
  JsonLogger log("ocr", LogLevel::kInfo, [](const std::string&) {});
  const absl::Time ts = absl::FromUnixMillis(1714564800123);  // 2024-05-01T12:00:00.123Z
  EXPECT_EQ(log.Format(ts, LogLevel::kWarn, "slow frame", {{"latency_ms", "250"}}),
            "{\"ts\":\"2024-05-01T12:00:00.123Z\",\"level\":\"warn\",\"service\":\"ocr\","
            "\"msg\":\"slow frame\",\"latency_ms\":\"250\"}\n");
}

TEST(JsonLoggerTest, EscapesStrings) {
  std::string out;
  AppendJsonString("a\"b\\c\nd\te\x01\x1f\x7f caf\xc3\xa9", &out);
  EXPECT_EQ(out, "\"a\\\"b\\\\c\\nd\\te\\u0001\\u001f\\u007f caf\xc3\xa9\"");
}

TEST(JsonLoggerTest, DropsRecordsBelowMinLevel) {
  std::vector<std::string> lines;
  JsonLogger log("svc", LogLevel::kWarn, [&](const std::string& line) { lines.push_back(line); });
  log.Debug("d");
  log.Info("i");
  log.Warn("w");
  log.Error("e", {{"k", "v"}});
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_THAT(lines[0], HasSubstr("\"level\":\"warn\""));
  EXPECT_THAT(lines[1], HasSubstr("\"level\":\"error\""));
  EXPECT_THAT(lines[1], HasSubstr("\"k\":\"v\"}"));
  log.set_min_level(LogLevel::kDebug);
  log.Debug("d2");
  EXPECT_EQ(lines.size(), 3u);
  EXPECT_THAT(lines[2], MatchesRegex("\\{\"ts\":\"[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:"
                                     "[0-9]{2}\\.[0-9]{3}Z\",\"level\":\"debug\".*\\}\n"));
}

TEST(JsonLoggerTest, ConcurrentWritersNeverInterleave) {
  std::string all;  // the sink runs under the logger's mutex
  JsonLogger log("svc", LogLevel::kInfo, [&](const std::string& line) { all += line; });
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&log, t] {
      for (int i = 0; i < 500; ++i) log.Info("hello", {{"thread", std::to_string(t)}});
    });
  }
  for (std::thread& t : threads) t.join();
  std::vector<std::string> lines = absl::StrSplit(all, '\n', absl::SkipEmpty());
  ASSERT_EQ(lines.size(), 2000u);
  for (const std::string& line : lines) {
    ASSERT_THAT(line, MatchesRegex("\\{\"ts\":\"[^\"]+\",\"level\":\"info\",\"service\":\"svc\","
                                   "\"msg\":\"hello\",\"thread\":\"[0-3]\"\\}"));
  }
}

TEST(JsonLoggerTest, ParsesLevels) {
  EXPECT_EQ(*ParseLogLevel("DEBUG"), LogLevel::kDebug);
  EXPECT_EQ(*ParseLogLevel("warning"), LogLevel::kWarn);
  EXPECT_EQ(ParseLogLevel("verbose").status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace signmap::runtime
