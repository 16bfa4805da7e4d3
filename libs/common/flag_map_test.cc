// ParseFlagMap (flag_map.h): both spellings, last value wins, and the two
// malformed cases.
#include "libs/common/flag_map.h"

#include <string>
#include <vector>

#include "gtest/gtest.h"

namespace signmap {
namespace {

bool Parse(std::vector<std::string> args, std::map<std::string, std::string>* flags) {
  args.insert(args.begin(), "tool");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  return ParseFlagMap(static_cast<int>(argv.size()), argv.data(), flags);
}

TEST(FlagMapTest, BothSpellingsAndLastValueWins) {
  std::map<std::string, std::string> f;
  ASSERT_TRUE(Parse({"--out", "voc.bowv", "--k=8", "--L", "4", "--k", "10", "--data="}, &f));
  EXPECT_EQ(f.at("out"), "voc.bowv");
  EXPECT_EQ(f.at("k"), "10");
  EXPECT_EQ(f.at("L"), "4");
  EXPECT_EQ(f.at("data"), "");  // "--data=" gives an empty value
  EXPECT_EQ(f.size(), 4u);
}

TEST(FlagMapTest, ValueMayStartWithDashes) {
  std::map<std::string, std::string> f;
  ASSERT_TRUE(Parse({"--world", "--odd"}, &f));
  EXPECT_EQ(f.at("world"), "--odd");
}

TEST(FlagMapTest, RejectsPositionalAndMissingValue) {
  std::map<std::string, std::string> f;
  EXPECT_FALSE(Parse({"positional"}, &f));
  f.clear();
  EXPECT_FALSE(Parse({"--out", "x", "--k"}, &f));
  f.clear();
  EXPECT_TRUE(Parse({}, &f));
  EXPECT_TRUE(f.empty());
}

}  // namespace
}  // namespace signmap
