#include "libs/datasets/text_io.h"

#include <zlib.h>

#include <cmath>
#include <limits>

#include "libs/datasets/test_util.h"

namespace signmap::datasets {
namespace {

using ::signmap::datasets::testing::IsOkAndHolds;
using ::signmap::datasets::testing::StatusIs;
using ::signmap::datasets::testing::TempDir;

std::string Gzip(const std::string& path, const std::string& content) {
  gzFile f = gzopen(path.c_str(), "wb");
  gzwrite(f, content.data(), static_cast<unsigned>(content.size()));
  gzclose(f);
  return path;
}

TEST(ReadFileToStringTest, ReadsPlainAndGzipFilesAlike) {
  TempDir tmp;
  const std::string text = "ODOM 1 2 3\nFLASER 1 2\n";
  EXPECT_THAT(ReadFileToString(tmp.Write("plain.log", text)), IsOkAndHolds(text));
  EXPECT_THAT(ReadFileToString(Gzip(tmp.Path("log.gz"), text)), IsOkAndHolds(text));
}

TEST(ReadFileToStringTest, MissingFileIsNotFound) {
  EXPECT_THAT(ReadFileToString("/nonexistent/x.txt"),
              StatusIs(absl::StatusCode::kNotFound, "/nonexistent/x.txt: no such file"));
}

TEST(ReadFileToStringTest, TruncatedGzipIsDataLoss) {
  TempDir tmp;
  std::string big;
  for (int i = 0; i < 20000; ++i) big += "ODOM " + std::to_string(i * 7919 % 10007) + "\n";
  const std::string gz = *ReadFileToString(Gzip(tmp.Path("full.gz"), big), 1 << 30);
  // ReadFileToString decompresses; re-read the raw bytes to truncate them.
  std::ifstream in(tmp.Path("full.gz"), std::ios::binary);
  const std::string raw((std::istreambuf_iterator<char>(in)), {});
  ASSERT_GT(raw.size(), 100u);
  const std::string cut = tmp.Write("cut.gz", raw.substr(0, raw.size() / 2));
  EXPECT_THAT(ReadFileToString(cut), StatusIs(absl::StatusCode::kDataLoss, "cut.gz: corrupt"));
}

TEST(ReadFileToStringTest, EnforcesSizeLimit) {
  TempDir tmp;
  EXPECT_THAT(ReadFileToString(tmp.Write("a", std::string(100, 'x')), 10),
              StatusIs(absl::StatusCode::kResourceExhausted, "limit of 10 bytes"));
}

TEST(SplitLinesTest, StripsBomAndCarriageReturnsAndNumbersLines) {
  const auto lines = SplitLines(
      "\xEF\xBB\xBF"
      "a,b\r\n\r\nlast");
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0].text, "a,b");
  EXPECT_EQ(lines[1].text, "");
  EXPECT_EQ(lines[2].number, 3);
  EXPECT_EQ(lines[2].text, "last");
}

TEST(ParseFiniteDoubleTest, AcceptsNumbersAndNamesFileLineFieldOnError) {
  EXPECT_DOUBLE_EQ(*ParseFiniteDouble("+1.5e3", "f", 1, "x"), 1500.0);
  EXPECT_DOUBLE_EQ(*ParseFiniteDouble("-0.25", "f", 1, "x"), -0.25);
  EXPECT_THAT(ParseFiniteDouble("nan", "f.txt", 7, "tx"),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "f.txt:7: tx: expected a finite number, got 'nan'"));
  EXPECT_THAT(
      ParseFiniteDouble("1.5abc", "f.txt", 2, "ty"),
      StatusIs(absl::StatusCode::kInvalidArgument, "f.txt:2: ty: expected a number, got '1.5abc'"));
  EXPECT_THAT(ParseFiniteDouble("", "f.txt", 3, "tz"),
              StatusIs(absl::StatusCode::kInvalidArgument, "f.txt:3: tz: missing value"));
  EXPECT_THAT(ParseInt("12x", "g", 4, "id"),
              StatusIs(absl::StatusCode::kInvalidArgument, "g:4: id: expected an integer"));
}

TEST(FormatDoubleTest, RoundTripsExactly) {
  for (const double v : {0.1, 1305031229.528748, -1e-300, 1.0 / 3.0, 123456789.0}) {
    EXPECT_EQ(*ParseFiniteDouble(FormatDouble(v), "", 0, ""), v);
  }
}

TEST(WrapAngleRadTest, KeepsInRangeValuesExactly) {
  EXPECT_EQ(WrapAngleRad(-0.000642), -0.000642);
  EXPECT_EQ(WrapAngleRad(M_PI), M_PI);
  EXPECT_NEAR(WrapAngleRad(3.5), 3.5 - 2 * M_PI, 1e-12);
  EXPECT_NEAR(WrapAngleRad(-M_PI), M_PI, 1e-12);
}

TEST(WriteStringToFileTest, WritesAndReportsUnwritablePaths) {
  TempDir tmp;
  ASSERT_TRUE(WriteStringToFile(tmp.Path("out.txt"), "hello").ok());
  EXPECT_THAT(ReadFileToString(tmp.Path("out.txt")), IsOkAndHolds(std::string("hello")));
  EXPECT_THAT(WriteStringToFile(tmp.Path("no/such/dir/out.txt"), "x"),
              StatusIs(absl::StatusCode::kPermissionDenied, "cannot open for writing"));
}

TEST(JoinPathTest, KeepsAbsolutePaths) {
  EXPECT_EQ(JoinPath("/data/tum", "rgb/1.png"), "/data/tum/rgb/1.png");
  EXPECT_EQ(JoinPath("/data/tum", "/abs/1.png"), "/abs/1.png");
  EXPECT_EQ(DirName("file.txt"), ".");
}

}  // namespace
}  // namespace signmap::datasets
