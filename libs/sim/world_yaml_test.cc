#include "libs/sim/world_yaml.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "absl/strings/str_split.h"
#include "libs/sim/builtin_worlds.h"

namespace signmap::sim {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

// Line numbers matter: the tests below refer to them.
const char* kBase =
    "name: test\n"                                            // 1
    "spaces:\n"                                               // 2
    "  - id: corridor\n"                                      // 3
    "    rect: {x_min: 0, y_min: -1, x_max: 10, y_max: 1}\n"  // 4
    "doors:\n"                                                // 5
    "  - id: d1\n"                                            // 6
    "    center: [2, 1]\n"                                    // 7
    "    normal: [0, -1]\n"                                   // 8
    "    width_m: 0.9\n"                                      // 9
    "    plate:\n"                                            // 10
    "      lines: [\"101\"]\n"                                // 11
    "  - id: d2\n"                                            // 12
    "    center: [5, -1]\n"                                   // 13
    "    normal: [0, 1]\n"                                    // 14
    "    width_m: 0.9\n"                                      // 15
    "start: {x_m: 1, y_m: 0, yaw_rad: 0}\n";                  // 16

// kBase with line `line` (1-based) replaced by `text` ("" deletes it).
std::string WithLine(int line, const std::string& text) {
  std::vector<std::string> lines = absl::StrSplit(kBase, '\n');
  lines[line - 1] = text;
  std::string out;
  for (const std::string& l : lines) {
    if (!l.empty()) out += l + "\n";
  }
  return out;
}

std::string Error(const std::string& text) {
  auto w = ParseWorldYaml(text, "test.yaml");
  EXPECT_FALSE(w.ok());
  EXPECT_EQ(w.status().code(), absl::StatusCode::kInvalidArgument);
  return std::string(w.status().message());
}

TEST(WorldYamlTest, BaseParses) {
  auto w = ParseWorldYaml(kBase, "test.yaml");
  ASSERT_TRUE(w.ok()) << w.status();
  ASSERT_EQ(w->doors.size(), 2u);
  EXPECT_EQ(w->doors[0].plate->lines, std::vector<std::string>{"101"});
  EXPECT_FALSE(w->doors[1].plate.has_value());
  EXPECT_DOUBLE_EQ(w->doors[1].recess_depth_m, Door().recess_depth_m);  // default
}

TEST(WorldYamlTest, BadTypeNamesLineAndField) {
  EXPECT_EQ(Error(WithLine(15, "    width_m: wide")),
            "test.yaml:15: doors[1].width_m: expected a number > 0, got \"wide\"");
}

TEST(WorldYamlTest, NegativeWidth) {
  EXPECT_EQ(Error(WithLine(9, "    width_m: -0.9")),
            "test.yaml:9: doors[0].width_m: expected a number > 0, got \"-0.9\"");
}

TEST(WorldYamlTest, UnknownKey) {
  EXPECT_THAT(Error(WithLine(9, "    widht_m: 0.9")),
              StartsWith("test.yaml:9: doors[0].widht_m: unknown key (expected one of: id,"));
  EXPECT_THAT(Error(std::string(kBase) + "colour: red\n"),
              StartsWith("test.yaml:17: colour: unknown key"));
}

TEST(WorldYamlTest, MissingRequiredField) {
  EXPECT_EQ(Error(WithLine(8, "")), "test.yaml:6: doors[0]: missing required field \"normal\"");
  EXPECT_EQ(Error(WithLine(11, "      offset_m: 0.75")),
            "test.yaml:11: doors[0].plate: missing required field \"lines\"");
}

TEST(WorldYamlTest, DuplicateIds) {
  EXPECT_THAT(
      Error(WithLine(12, "  - id: d1")),
      StartsWith("test.yaml:12: doors[1].id: duplicate id \"d1\" (first used by doors[0])"));
}

TEST(WorldYamlTest, DoorNotOnAWall) {
  EXPECT_THAT(Error(WithLine(13, "    center: [5, 0.5]")),
              StartsWith("test.yaml:13: doors[1].center: door at (5, 0.5)"));
  EXPECT_THAT(Error(WithLine(14, "    normal: [0, -1]")),  // facing into the wall
              StartsWith("test.yaml:13: doors[1].center:"));
  EXPECT_THAT(Error(WithLine(14, "    normal: [0.6, 0.8]")),
              StartsWith("test.yaml:14: doors[1].normal: must be an axis-aligned unit vector"));
}

TEST(WorldYamlTest, PlateOverTheOpeningIsRejected) {
  std::string text = WithLine(11, "      lines: [\"101\"]\n      offset_m: 0.1");
  EXPECT_THAT(Error(text), StartsWith("test.yaml:12: doors[0].plate.offset_m: plate centre"));
}

TEST(WorldYamlTest, SyntaxErrorHasALine) {
  EXPECT_THAT(Error(WithLine(7, "    center: [2, 1")), StartsWith("test.yaml:"));
  EXPECT_THAT(Error(WithLine(7, "    center: [2, 1")), HasSubstr("YAML error"));
}

TEST(WorldYamlTest, WrongShapes) {
  EXPECT_EQ(Error(WithLine(7, "    center: [2]")),
            "test.yaml:7: doors[0].center: expected a list of two numbers [x, y], got a list");
  EXPECT_EQ(Error(WithLine(11, "      lines: \"101\"")),
            "test.yaml:11: doors[0].plate.lines: expected a list of strings, got \"101\"");
  EXPECT_THAT(Error("name: x\n"), HasSubstr("missing required field \"spaces\""));
  EXPECT_THAT(Error(""), HasSubstr("empty world file"));
}

TEST(WorldYamlTest, StartOutsideFreeSpace) {
  EXPECT_THAT(Error(WithLine(16, "start: {x_m: 20, y_m: 0, yaw_rad: 0}")),
              StartsWith("test.yaml:16: start: start position (20, 0) is not in free space"));
}

TEST(WorldYamlTest, BuiltinWorldsRoundTrip) {
  for (const std::string& name : BuiltinWorldNames()) {
    SCOPED_TRACE(name);
    const World w = BuiltinWorld(name).value();
    const std::string yaml = WorldToYaml(w);
    auto back = ParseWorldYaml(yaml, name + ".yaml");
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_EQ(WorldToYaml(*back), yaml);
    EXPECT_EQ(back->doors.size(), w.doors.size());
    EXPECT_EQ(back->signs.size(), w.signs.size());
    EXPECT_EQ(back->tour.size(), w.tour.size());
    for (size_t i = 0; i < w.doors.size(); ++i) {
      EXPECT_EQ(back->doors[i].center, w.doors[i].center);
      EXPECT_EQ(back->doors[i].plate->lines, w.doors[i].plate->lines);
      EXPECT_EQ(back->doors[i].plate->style.background, w.doors[i].plate->style.background);
    }
    for (size_t i = 0; i < w.signs.size(); ++i) {
      EXPECT_EQ(back->signs[i].kind, w.signs[i].kind);
      EXPECT_EQ(back->signs[i].lines, w.signs[i].lines);
    }
    EXPECT_EQ(back->start.x_m, w.start.x_m);
  }
}

TEST(WorldYamlTest, NumbersRoundTripExactly) {
  World w = BuiltinWorld("hotel5").value();
  w.doors[0].plate->laser_reflectivity = 0.1 + 0.2;  // 0.30000000000000004
  auto back = ParseWorldYaml(WorldToYaml(w), "x");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->doors[0].plate->laser_reflectivity, 0.1 + 0.2);
}

}  // namespace
}  // namespace signmap::sim
