// `signmap map export` end to end: a corridor map is written to an SQLite
// store through SemanticMap (merging, topology), then the built `signmap`
// binary exports every format and the files are read back.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <unistd.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "libs/datasets/occupancy_map_io.h"
#include "libs/datasets/trajectory_io.h"
#include "libs/semantic_map/semantic_map.h"
#include "libs/semantic_map/sqlite_map_store.h"

namespace {

namespace fs = std::filesystem;
namespace sm = signmap::semantic_map;

const std::string kSignmap = std::string(SIGNMAP_BINARY_DIR) + "/bin/signmap";

// Runs the CLI; returns the exit code, stdout in *out, stderr in *err.
int RunCli(const std::string& args, std::string* out = nullptr, std::string* err = nullptr) {
  // CTest runs each test in its own process, in parallel: keep files per process.
  const std::string log =
      ::testing::TempDir() + "/map_cli_stdout_" + std::to_string(::getpid()) + ".txt";
  const std::string cmd = kSignmap + " " + args + " > " + log + " 2> " + log + ".err";
  const int rc = std::system(cmd.c_str());
  auto slurp = [](const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  if (out) *out = slurp(log);
  if (err) *err = slurp(log + ".err");
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int Count(const std::string& haystack, const std::string& needle) {
  int n = 0;
  for (size_t at = haystack.find(needle); at != std::string::npos;
       at = haystack.find(needle, at + 1)) {
    ++n;
  }
  return n;
}

// A 20 m corridor along x (walls at y = ±1 m, door gaps), driven along y = 0
// with signs beside the doors, each read two or three times with OCR slips.
class MapExportCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(::testing::TempDir() + "/map_cli_" + std::to_string(::getpid()));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    db_ = new std::string(*dir_ + "/map.db");
    auto store = sm::SqliteMapStore::Open({*db_});
    ASSERT_TRUE(store.ok()) << store.status();
    absl::Time now = absl::FromUnixSeconds(1'700'000'000);
    auto map =
        sm::SemanticMap::Create(store->get(), {}, [&now] { return now += absl::Milliseconds(1); });
    ASSERT_TRUE(map.ok()) << map.status();
    sm::SemanticMap& m = **map;
    sm::MapInfo info;
    info.map_id = "corridor";
    info.display_name = "Corridor, 5th floor";
    ASSERT_TRUE(m.CreateMap(info).ok());

    sm::OccupancyGrid grid;
    grid.resolution_m = 0.05;
    grid.origin = {-1.0, -1.5, 0.0};
    grid.width = 440;  // x ∈ [-1, 21)
    grid.height = 60;  // y ∈ [-1.5, 1.5)
    grid.cells.assign(grid.width * grid.height, -1);
    const double doors[] = {3.0, 6.0, 9.0, 12.0, 15.0, 17.0};
    for (int r = 0; r < grid.height; ++r) {
      for (int c = 0; c < grid.width; ++c) {
        const double x = -1.0 + (c + 0.5) * 0.05, y = -1.5 + (r + 0.5) * 0.05;
        int8_t v = -1;
        if (x > -0.1 && x < 20.1 && std::abs(y) < 1.0) v = 0;                      // the corridor
        if (std::abs(std::abs(y) - 1.05) < 0.05 && x > -0.2 && x < 20.2) v = 100;  // walls
        if ((std::abs(x + 0.15) < 0.05 || std::abs(x - 20.15) < 0.05) && std::abs(y) < 1.1) v = 100;
        for (const double d : doors) {
          if (std::abs(x - d - 0.6) < 0.45 && std::abs(std::abs(y) - 1.05) < 0.06) v = 0;
        }
        grid.cells[r * grid.width + c] = v;
      }
    }
    ASSERT_TRUE(m.PutOccupancyGrid("corridor", grid).ok());

    std::vector<sm::Keyframe> keyframes;
    for (int i = 0; i <= 40; ++i) {
      sm::Keyframe k;
      k.id = i + 1;
      k.stamp = absl::FromUnixSeconds(1'700'000'000) + absl::Milliseconds(500 * i);
      k.pose.position_m = {0.5 * i, 0.02 * std::sin(i), 0.3};
      keyframes.push_back(k);
    }
    ASSERT_TRUE(m.AddKeyframes("corridor", "kf-1", keyframes).ok());

    struct Sign {
      double x, y;
      std::vector<std::string> reads;
    };
    const std::vector<Sign> signs = {{3.0, 1.0, {"510", "510", "5lO"}},
                                     {6.0, -1.0, {"511", "511"}},
                                     {9.0, 1.0, {"Room 512", "Room 5l2", "Room 512"}},
                                     {12.0, -1.0, {"Dr. John Sn", "in Smith", "Dr. John Smith"}},
                                     {15.0, 1.0, {"514", "514"}},
                                     {17.0, -1.0, {"Kitchen", "Kitchen"}}};
    std::vector<sm::TextObservation> observations;
    for (const Sign& s : signs) {
      for (size_t i = 0; i < s.reads.size(); ++i) {
        sm::TextObservation o;
        o.text = s.reads[i];
        o.confidence = 0.8;
        o.position_m = {s.x + 0.03 * i, s.y, 1.5};
        o.normal = {0, s.y > 0 ? -1.0 : 1.0, 0};
        o.camera_pose.position_m = {s.x - 1.0 + 0.5 * i, 0, 1.2};
        o.source_keyframe_id = static_cast<int64_t>(2 * s.x) + 1;
        o.observe_time = absl::FromUnixSeconds(1'700'000'000) + absl::Seconds(s.x);
        observations.push_back(o);
      }
    }
    auto added = m.AddTextObservations("corridor", "obs-1", observations);
    ASSERT_TRUE(added.ok()) << added.status();
    auto graph = m.BuildTopologicalGraph("corridor");
    ASSERT_TRUE(graph.ok()) << graph.status();

    std::vector<sm::MapPoint> points;
    for (int i = 0; i < 200; ++i) {
      sm::MapPoint p;
      p.id = i + 1;
      p.position_m = {0.1 * i, i % 2 ? 1.0 : -1.0, 0.2 + 0.01 * (i % 150)};
      points.push_back(p);
    }
    ASSERT_TRUE(m.AddMapPoints("corridor", "pts-1", points).ok());
    auto landmarks = m.ListTextLandmarks("corridor", {100, ""});
    ASSERT_TRUE(landmarks.ok());
    landmark_count_ = static_cast<int>(landmarks->items.size());
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete db_;
  }

  std::string Export(const std::string& format, const std::string& out, int expected_rc = 0) {
    std::string stdout_text, stderr_text;
    EXPECT_EQ(
        RunCli("map export --db " + *db_ + " --map corridor --format " + format + " --out " + out,
               &stdout_text, &stderr_text),
        expected_rc)
        << stderr_text;
    return stdout_text;
  }

  static std::string* dir_;
  static std::string* db_;
  static int landmark_count_;
};

std::string* MapExportCliTest::dir_ = nullptr;
std::string* MapExportCliTest::db_ = nullptr;
int MapExportCliTest::landmark_count_ = 0;

// Six signs; the misread "5lO" of "510" stays a landmark of its own: with
// three characters one match short of exact cannot reach paper 001's
// merge score of 4. The other misreads merge.
TEST_F(MapExportCliTest, MergingLeftOneLandmarkPerSignButTheShortMisread) {
  EXPECT_EQ(landmark_count_, 7);
}

TEST_F(MapExportCliTest, PgmAndYamlReadBack) {
  const std::string out = Export("pgm", *dir_ + "/corridor");
  EXPECT_THAT(out, ::testing::HasSubstr("corridor.yaml"));
  EXPECT_THAT(out, ::testing::HasSubstr("corridor.pgm"));
  auto grid = signmap::datasets::ReadMapServerMap(*dir_ + "/corridor.yaml");
  ASSERT_TRUE(grid.ok()) << grid.status();
  EXPECT_EQ(grid->width, 440);
  EXPECT_EQ(grid->height, 60);
  EXPECT_DOUBLE_EQ(grid->origin.x_m, -1.0);
}

TEST_F(MapExportCliTest, GeoJsonHasLandmarksAndTheGraph) {
  const std::string path = *dir_ + "/corridor.geojson";
  Export("geojson", path);
  const std::string json = Slurp(path);
  EXPECT_THAT(json, ::testing::StartsWith("{\"type\": \"FeatureCollection\""));
  EXPECT_EQ(Count(json, "\"layer\": \"landmark\""), landmark_count_);
  EXPECT_THAT(json, ::testing::HasSubstr("\"text\": \"Dr. John Smith\""));
  EXPECT_GE(Count(json, "\"layer\": \"node\""), 2);
  EXPECT_GE(Count(json, "\"type\": \"LineString\""), 2);
  const std::string route = *dir_ + "/route.geojson";
  ASSERT_EQ(RunCli("map export --db " + *db_ +
                   " --map corridor --format geojson --graph_only "
                   "--out " +
                   route),
            0);
  EXPECT_EQ(Count(Slurp(route), "\"layer\": \"landmark\""), 0);
}

TEST_F(MapExportCliTest, TumHasOnePosePerKeyframe) {
  const std::string path = *dir_ + "/keyframes.tum";
  Export("tum", path);
  auto poses = signmap::datasets::ReadTumTrajectory(path);
  ASSERT_TRUE(poses.ok()) << poses.status();
  ASSERT_EQ(poses->size(), 41u);
  EXPECT_DOUBLE_EQ(poses->back().position_m.x(), 20.0);
}

TEST_F(MapExportCliTest, PcdHasEveryMapPoint) {
  const std::string path = *dir_ + "/points.pcd";
  Export("pcd", path);
  const std::string pcd = Slurp(path);
  EXPECT_THAT(pcd, ::testing::HasSubstr("VERSION 0.7\nFIELDS x y z\n"));
  EXPECT_THAT(pcd, ::testing::HasSubstr("\nPOINTS 200\nDATA ascii\n"));
  EXPECT_EQ(Count(pcd, "\n"), 11 + 200);
}

TEST_F(MapExportCliTest, PngDecodes) {
  const std::string path = *dir_ + "/corridor.png";
  Export("png", path);
  const cv::Mat png = cv::imread(path);
  ASSERT_FALSE(png.empty());
  EXPECT_GE(png.cols, 760);
  EXPECT_GT(png.cols, png.rows);  // a corridor along x is a wide picture
  if (const char* keep = std::getenv("SIGNMAP_KEEP_MAP_PNG"))
    fs::copy_file(path, keep, fs::copy_options::overwrite_existing);
}

TEST_F(MapExportCliTest, ErrorsHaveTheRightExitCodes) {
  std::string err;
  EXPECT_EQ(RunCli("map export --db " + *db_ + " --map nope --format png --out /tmp/x.png", nullptr,
                   &err),
            1);
  EXPECT_THAT(err, ::testing::HasSubstr("not found"));
  EXPECT_EQ(RunCli("map export --db " + *dir_ +
                       "/missing.db --map corridor --format png "
                       "--out /tmp/x.png",
                   nullptr, &err),
            1);
  EXPECT_FALSE(fs::exists(*dir_ + "/missing.db")) << "export must not create a database";
  EXPECT_EQ(RunCli("map export --db " + *db_ + " --map corridor --format svg --out /tmp/x"), 2);
  EXPECT_EQ(RunCli("map export --db " + *db_ + " --map corridor --format png"), 2);
  EXPECT_EQ(RunCli("map"), 2);
  EXPECT_EQ(RunCli("map frobnicate"), 2);
}

}  // namespace
