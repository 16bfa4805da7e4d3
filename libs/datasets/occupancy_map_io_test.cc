#include "libs/datasets/occupancy_map_io.h"

#include "libs/datasets/test_util.h"

namespace signmap::datasets {
namespace {

using ::signmap::datasets::testing::StatusIs;
using ::signmap::datasets::testing::TempDir;
using ::testing::ElementsAre;

constexpr char kYaml[] =
    "image: m.pgm\nresolution: 0.05\norigin: [-1.0, 2.0, 0.5]\nnegate: 0\n"
    "occupied_thresh: 0.65\nfree_thresh: 0.196\n";

// A 3x2 map, image row 0 (top): occupied, free, unknown; row 1: free x3.
constexpr char kAsciiPgm[] = "P2\n# comment\n3 2\n255\n0 254 205\n254 254 254\n";

TEST(ReadMapServerMapTest, AsciiPgmWithImageRowZeroAtTop) {
  TempDir tmp;
  tmp.Write("maps/m.pgm", kAsciiPgm);
  const auto grid = ReadMapServerMap(tmp.Write("maps/m.yaml", kYaml));
  ASSERT_TRUE(grid.ok()) << grid.status();
  EXPECT_EQ(grid->width, 3);
  EXPECT_EQ(grid->height, 2);
  EXPECT_DOUBLE_EQ(grid->resolution_m, 0.05);
  EXPECT_DOUBLE_EQ(grid->origin.x_m, -1.0);
  EXPECT_DOUBLE_EQ(grid->origin.yaw_rad, 0.5);
  // Grid row 0 is the bottom = image row 1.
  EXPECT_THAT(grid->cells, ElementsAre(0, 0, 0, 100, 0, -1));
  EXPECT_EQ(grid->At(0, 1), OccupancyGrid::kOccupied);
}

TEST(ReadMapServerMapTest, BinaryPgmNegateAndScaleMode) {
  TempDir tmp;
  const std::string pixels = {'\x00', '\xff', '\x80'};
  tmp.Write("m.pgm", std::string("P5\n3 1\n255\n") + pixels);
  std::string yaml = kYaml;
  yaml.replace(yaml.find("negate: 0"), 9, "negate: 1");
  auto grid = ReadMapServerMap(tmp.Write("m.yaml", yaml));
  ASSERT_TRUE(grid.ok()) << grid.status();
  EXPECT_THAT(grid->cells, ElementsAre(0, 100, -1));  // negated: black is free

  yaml = std::string(kYaml) + "mode: scale\n";
  grid = ReadMapServerMap(tmp.Write("s.yaml", yaml));
  ASSERT_TRUE(grid.ok()) << grid.status();
  // 0x80: p = 127/255 = 0.498 → 1 + 98 * (0.498 - 0.196) / (0.65 - 0.196) = 66.
  EXPECT_THAT(grid->cells, ElementsAre(100, 0, 66));
}

TEST(ReadMapServerMapTest, SixteenBitPgmIsRescaled) {
  TempDir tmp;
  tmp.Write("m.pgm", std::string("P5 2 1 65535\n") + std::string("\xff\xff\x00\x00", 4));
  const auto image = ReadPgm(tmp.Path("m.pgm"));
  ASSERT_TRUE(image.ok()) << image.status();
  EXPECT_EQ(image->at<uint8_t>(0, 0), 255);
  EXPECT_EQ(image->at<uint8_t>(0, 1), 0);
}

TEST(WriteMapServerMapTest, RoundTripsEveryCellAndTheMetadata) {
  TempDir tmp;
  OccupancyGrid grid;
  grid.width = 4;
  grid.height = 3;
  grid.resolution_m = 0.025;
  grid.origin = {-12.5, 3.25, 0.1};
  grid.cells = {0, 100, -1, 0, 100, 100, -1, -1, 0, 0, 0, 100};
  EXPECT_THAT(WriteMapServerMap(grid, tmp.Path("out/map.yaml")),  // folder does not exist
              StatusIs(absl::StatusCode::kPermissionDenied, "map.pgm: cannot open for writing"));
  std::filesystem::create_directories(tmp.Path("out"));
  ASSERT_TRUE(WriteMapServerMap(grid, tmp.Path("out/map.yaml")).ok());
  const auto back = ReadMapServerMap(tmp.Path("out/map.yaml"));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->width, 4);
  EXPECT_EQ(back->height, 3);
  EXPECT_EQ(back->resolution_m, 0.025);
  EXPECT_EQ(back->origin.x_m, -12.5);
  EXPECT_EQ(back->origin.yaw_rad, 0.1);
  EXPECT_EQ(back->cells, grid.cells);
  // The saver's pixel values: top image row = grid row 2.
  const auto image = ReadPgm(tmp.Path("out/map.pgm"));
  ASSERT_TRUE(image.ok());
  EXPECT_EQ(image->at<uint8_t>(0, 0), 254);  // cell (0, 2) = 0
  EXPECT_EQ(image->at<uint8_t>(0, 3), 0);    // cell (3, 2) = 100
  EXPECT_EQ(image->at<uint8_t>(2, 1), 0);    // cell (1, 0) = 100
  EXPECT_EQ(image->at<uint8_t>(2, 2), 205);  // cell (2, 0) = -1

  grid.cells.pop_back();
  EXPECT_THAT(WriteMapServerMap(grid, tmp.Path("out/bad.yaml")),
              StatusIs(absl::StatusCode::kInvalidArgument, "grid is 4x3 but has 11 cells"));
}

TEST(ReadMapServerMapTest, MalformedYamlNamesFileLineAndField) {
  TempDir tmp;
  tmp.Write("m.pgm", kAsciiPgm);
  auto with = [&](const std::string& from, const std::string& to) {
    std::string yaml = kYaml;
    yaml.replace(yaml.find(from), from.size(), to);
    return tmp.Write("m.yaml", yaml);
  };
  EXPECT_THAT(ReadMapServerMap(with("resolution: 0.05", "resolution: .nan")),
              StatusIs(absl::StatusCode::kInvalidArgument, "m.yaml:2: resolution: expected a"));
  EXPECT_THAT(ReadMapServerMap(with("resolution: 0.05", "resolution: -1")),
              StatusIs(absl::StatusCode::kInvalidArgument, "m.yaml:2: resolution: must be > 0"));
  EXPECT_THAT(
      ReadMapServerMap(with("origin: [-1.0, 2.0, 0.5]", "origin: [1, 2]")),
      StatusIs(absl::StatusCode::kInvalidArgument, "m.yaml:3: origin: expected [x, y, yaw]"));
  EXPECT_THAT(ReadMapServerMap(with("free_thresh: 0.196", "free_thresh: 0.7")),
              StatusIs(absl::StatusCode::kInvalidArgument, "m.yaml:6: free_thresh: need 0 <="));
  EXPECT_THAT(ReadMapServerMap(with("negate: 0\n", "")),
              StatusIs(absl::StatusCode::kInvalidArgument, "m.yaml: negate: missing"));
  EXPECT_THAT(ReadMapServerMap(with("origin: [-1.0, 2.0, 0.5]", "origin: [1, 2")),
              StatusIs(absl::StatusCode::kInvalidArgument, "m.yaml:4: invalid YAML"));
  EXPECT_THAT(ReadMapServerMap(with("image: m.pgm", "image: gone.pgm")),
              StatusIs(absl::StatusCode::kNotFound, "gone.pgm: no such file"));
  EXPECT_THAT(ReadMapServerMap(tmp.Path("none.yaml")),
              StatusIs(absl::StatusCode::kNotFound, "none.yaml"));
}

TEST(ReadPgmTest, MalformedImages) {
  TempDir tmp;
  EXPECT_THAT(ReadPgm(tmp.Write("a.pgm", "P6\n1 1\n255\nabc")),
              StatusIs(absl::StatusCode::kInvalidArgument, "a.pgm:1: magic: expected P5"));
  EXPECT_THAT(ReadPgm(tmp.Write("b.pgm", "P5\n4 4\n255\n0123")),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "b.pgm: raster: truncated: expected 16 bytes of pixel data, got 4"));
  EXPECT_THAT(ReadPgm(tmp.Write("c.pgm", "P2\n2 2\n255\n0 1\n2\n")),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "c.pgm:6: raster: truncated: expected 4 samples, got 3"));
  EXPECT_THAT(
      ReadPgm(tmp.Write("d.pgm", "P2\n2 1\n15\n0 16\n")),
      StatusIs(absl::StatusCode::kInvalidArgument, "d.pgm:4: pixel 1: sample 16 outside [0, 15]"));
  EXPECT_THAT(ReadPgm(tmp.Write("e.pgm", "P5\n-3 2\n255\n")),
              StatusIs(absl::StatusCode::kInvalidArgument, "e.pgm:2: width: -3 is outside"));
  EXPECT_THAT(ReadPgm(tmp.Write("f.pgm", "P5\n100000 100000\n255\n")),
              StatusIs(absl::StatusCode::kResourceExhausted, "exceeds the limit"));
  EXPECT_THAT(ReadPgm(tmp.Write("g.pgm", "P5\n2 2\n")),
              StatusIs(absl::StatusCode::kInvalidArgument, "g.pgm:3: maxval: missing"));
}

TEST(WillowMapTest, ReadsRealMap) {
  SIGNMAP_REQUIRE_SHARED_DATA(dir, "willow_map");
  const auto coarse = ReadMapServerMap(dir + "/willow-full-0.10.yaml");
  ASSERT_TRUE(coarse.ok()) << coarse.status();
  EXPECT_EQ(coarse->width, 584);
  EXPECT_EQ(coarse->height, 526);
  EXPECT_DOUBLE_EQ(coarse->resolution_m, 0.1);
  const auto fine = ReadMapServerMap(dir + "/willow-full-0.05.yaml");
  ASSERT_TRUE(fine.ok()) << fine.status();
  EXPECT_EQ(fine->width, 1165);
  EXPECT_EQ(fine->height, 945);
  size_t counts[3] = {0, 0, 0};  // unknown, free, occupied
  for (const int8_t c : coarse->cells) ++counts[c < 0 ? 0 : (c == 0 ? 1 : 2)];
  // Counts from an independent Python reading of the PGM with the same thresholds.
  EXPECT_EQ(counts[0], 165508u);
  EXPECT_EQ(counts[1], 134715u);
  EXPECT_EQ(counts[2], 6961u);
}

}  // namespace
}  // namespace signmap::datasets
