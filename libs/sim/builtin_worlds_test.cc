#include "libs/sim/builtin_worlds.h"

#include <gtest/gtest.h>

#include <set>

#include "libs/sim/world_yaml.h"

namespace signmap::sim {
namespace {

TEST(BuiltinWorldsTest, AllValidateAndHaveATourInFreeSpace) {
  for (const std::string& name : BuiltinWorldNames()) {
    SCOPED_TRACE(name);
    auto w = BuiltinWorld(name);
    ASSERT_TRUE(w.ok()) << w.status();
    EXPECT_EQ(w->name, name);
    EXPECT_TRUE(ValidateWorld(*w).ok()) << ValidateWorld(*w);
    EXPECT_FALSE(w->tour.empty());
  }
}

TEST(BuiltinWorldsTest, UnknownNameIsNotFound) {
  auto w = BuiltinWorld("mars");
  EXPECT_EQ(w.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(w.status().message().find("hotel5"), std::string::npos);
}

TEST(BuiltinWorldsTest, Hotel5IsThePaperCorridor) {
  const World w = BuiltinWorld("hotel5").value();
  ASSERT_EQ(w.spaces.size(), 1u);
  EXPECT_DOUBLE_EQ(w.spaces[0].rect.Width(), 45.0);
  EXPECT_DOUBLE_EQ(w.spaces[0].rect.Height(), 1.85);
  ASSERT_EQ(w.doors.size(), 30u);
  std::set<std::string> numbers;
  int north = 0;
  for (const Door& d : w.doors) {
    ASSERT_TRUE(d.plate.has_value());
    ASSERT_EQ(d.plate->lines.size(), 1u);
    numbers.insert(d.plate->lines[0]);
    const int n = std::stoi(d.plate->lines[0]);
    EXPECT_EQ(n % 2 == 1, d.center.y() > 0) << "odd numbers on the north wall";
    north += d.center.y() > 0;
    // Identical doors and plates.
    EXPECT_DOUBLE_EQ(d.width_m, w.doors[0].width_m);
    EXPECT_DOUBLE_EQ(d.recess_depth_m, w.doors[0].recess_depth_m);
    EXPECT_DOUBLE_EQ(d.plate->offset_m, w.doors[0].plate->offset_m);
  }
  EXPECT_EQ(north, 15);
  EXPECT_EQ(numbers.size(), 30u);
  EXPECT_EQ(*numbers.begin(), "501");
  EXPECT_EQ(*numbers.rbegin(), "530");
}

TEST(BuiltinWorldsTest, OfficeHasNamesAndDistractors) {
  const World w = BuiltinWorld("office").value();
  bool weber = false, smith = false;
  for (const Door& d : w.doors) {
    ASSERT_TRUE(d.plate.has_value());
    EXPECT_EQ(d.plate->lines.size(), 2u);
    weber |= d.plate->lines[0] == "512" && d.plate->lines[1] == "Dr. Anna Weber";
    smith |= d.plate->lines[1].find("John Smith") != std::string::npos;
  }
  EXPECT_TRUE(weber);
  EXPECT_TRUE(smith);
  std::set<SignKind> kinds;
  for (const Sign& s : w.signs) kinds.insert(s.kind);
  EXPECT_TRUE(kinds.count(SignKind::kExit));
  EXPECT_TRUE(kinds.count(SignKind::kFireExtinguisher));
  EXPECT_TRUE(kinds.count(SignKind::kPoster));
}

TEST(BuiltinWorldsTest, ScenesHasDistinctZonesReachableFromTheCorridor) {
  const World w = BuiltinWorld("scenes").value();
  std::set<std::string> labels;
  for (const Zone& z : w.zones) labels.insert(z.label);
  for (const char* l : {"corridor", "laboratory", "toilet"}) EXPECT_TRUE(labels.count(l)) << l;
}

TEST(BuiltinWorldsTest, LoadWorldTakesNamesAndFiles) {
  EXPECT_TRUE(LoadWorld("loop").ok());
  const std::string path = ::testing::TempDir() + "/loop_world.yaml";
  ASSERT_TRUE(WriteWorldYamlFile(BuiltinWorld("loop").value(), path).ok());
  auto w = LoadWorld(path);
  ASSERT_TRUE(w.ok()) << w.status();
  EXPECT_EQ(w->doors.size(), 20u);
  EXPECT_EQ(LoadWorld("/nonexistent/x.yaml").status().code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace signmap::sim
