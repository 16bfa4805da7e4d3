#include "libs/sim/recorder.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "libs/sim/builtin_worlds.h"

namespace signmap::sim {
namespace {

namespace fs = std::filesystem;

// Every file under `dir` (relative path → bytes).
std::map<std::string, std::string> ReadTree(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::ifstream in(e.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    out[fs::relative(e.path(), dir).string()] = ss.str();
  }
  return out;
}

std::map<std::string, std::string> Record(const std::string& name, uint64_t seed, bool images,
                                          int frames = 12) {
  const std::string dir = ::testing::TempDir() + "/rec_" + name;
  fs::remove_all(dir);
  RecorderOptions o;
  o.out_dir = dir;
  o.seed = seed;
  o.max_frames = frames;
  o.write_images = images;
  o.write_depth = images;
  auto s = RecordDataset(BuiltinWorld("hotel5").value(), o);
  EXPECT_TRUE(s.ok()) << s.status();
  if (s.ok()) {
    EXPECT_EQ(s->frames, frames);
  }
  return ReadTree(dir);
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string l; std::getline(ss, l);) {
    if (!l.empty() && l[0] != '#') out.push_back(l);
  }
  return out;
}

TEST(RecorderTest, SameSeedSameBytesWithoutImages) {
  const auto a = Record("a", 7, false), b = Record("b", 7, false), c = Record("c", 8, false);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [path, bytes] : a) EXPECT_EQ(bytes, b.at(path)) << path;
  EXPECT_NE(a.at("scans.txt"), c.at("scans.txt"));
  EXPECT_NE(a.at("odometry.txt"), c.at("odometry.txt"));
  EXPECT_EQ(a.at("base_groundtruth.txt"), c.at("base_groundtruth.txt"));  // truth is noise-free
}

TEST(RecorderTest, FilesFollowTheDocumentedFormats) {
  const auto files = Record("fmt", 1, false);
  for (const char* f :
       {"groundtruth.txt", "base_groundtruth.txt", "odometry.txt", "scans.txt", "camera.yaml",
        "plates.yaml", "plates.txt", "doors.txt", "zones.txt", "world.yaml"}) {
    EXPECT_TRUE(files.count(f)) << f;
  }
  EXPECT_EQ(files.count("rgb.txt"), 0u);
  const auto gt = Lines(files.at("groundtruth.txt"));
  ASSERT_EQ(gt.size(), 12u);
  double stamp, tx, ty, tz, qx, qy, qz, qw;
  std::istringstream(gt[3]) >> stamp >> tx >> ty >> tz >> qx >> qy >> qz >> qw;
  EXPECT_NEAR(stamp, 0.3, 1e-9);
  EXPECT_NEAR(tz, CameraMount().height_m, 1e-6);
  EXPECT_NEAR(qx * qx + qy * qy + qz * qz + qw * qw, 1.0, 1e-5);
  const auto scans = Lines(files.at("scans.txt"));
  ASSERT_EQ(scans.size(), 12u);
  std::istringstream scan(scans[0]);
  double angle_min, inc, rmin, rmax;
  int n;
  scan >> stamp >> angle_min >> inc >> rmin >> rmax >> n;
  EXPECT_EQ(n, 400);
  std::vector<std::string> rest;
  for (std::string t; scan >> t;) rest.push_back(t);
  EXPECT_EQ(rest.size(), 800u);
  // The start pose faces down the 45 m corridor: the forward beam has no return.
  EXPECT_EQ(rest[200], "inf");
  EXPECT_EQ(Lines(files.at("odometry.txt")).size(), 12u);
  EXPECT_EQ(Lines(files.at("plates.txt")).size(), 30u);
}

TEST(RecorderTest, SameSeedSameBytesWithImages) {
  const auto a = Record("ia", 3, true, 4), b = Record("ib", 3, true, 4);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(a.count("rgb/0.000000.png"));
  EXPECT_TRUE(a.count("depth/0.300000.png"));
  EXPECT_EQ(Lines(a.at("rgb.txt")).size(), 4u);
  for (const auto& [path, bytes] : a) EXPECT_EQ(bytes, b.at(path)) << path;
}

TEST(RecorderTest, CameraPansTowardPlatesAtDoorAreas) {
  // Drive 60 frames (6 s, ~2.5 m): the robot passes door pair 501/502 at x = 1.5.
  const auto files = Record("pan", 1, false, 60);
  const auto gt = Lines(files.at("groundtruth.txt"));
  double max_sideways = 0;
  for (const std::string& l : gt) {
    double s, tx, ty, tz, qx, qy, qz, qw;
    std::istringstream(l) >> s >> tx >> ty >> tz >> qx >> qy >> qz >> qw;
    const Eigen::Vector3d z = Eigen::Quaterniond(qw, qx, qy, qz) * Eigen::Vector3d::UnitZ();
    max_sideways = std::max(max_sideways, std::abs(z.y()));  // optical axis toward a wall
  }
  EXPECT_GT(max_sideways, 0.7);
}

TEST(RecorderTest, RejectsBadOptions) {
  RecorderOptions o;
  EXPECT_FALSE(RecordDataset(BuiltinWorld("loop").value(), o).ok());  // no out_dir
  o.out_dir = ::testing::TempDir() + "/rec_bad";
  o.rate_hz = 0;
  EXPECT_FALSE(RecordDataset(BuiltinWorld("loop").value(), o).ok());
  World no_tour = BuiltinWorld("loop").value();
  no_tour.tour.clear();
  o.rate_hz = 10;
  EXPECT_EQ(RecordDataset(no_tour, o).status().code(), absl::StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace signmap::sim
