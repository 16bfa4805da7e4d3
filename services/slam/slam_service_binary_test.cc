// Starts the built signmap-map-service (temp SQLite file) and
// signmap-slam-service (127.0.0.1, OS-chosen ports via --port_file) and runs
// the docs/slam-service.md calls with `buf curl` through server reflection:
// CreateSession, a Track stream from a file (a simulator scan of hotel5 plus
// a bad one), GetOccupancyGrid, DeleteSession storing the grid in
// map-service; then a session with a camera: CreateSession with a
// CameraDescription, Track with PNG camera frames (one of the wrong size),
// the camera trajectory and RecognizePlace. Both exit 0 on SIGTERM.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "libs/sim/builtin_worlds.h"
#include "libs/sim/laser.h"
#include "services/runtime/testing/test_support.h"

namespace {

using signmap::runtime::test_support::MakeTempDir;
using signmap::runtime::test_support::RemoveTree;
using signmap::runtime::test_support::RunCommand;
using signmap::runtime::test_support::WriteFile;
using ::testing::HasSubstr;

constexpr char kBuf[] = SIGNMAP_SOURCE_DIR "/node_modules/.bin/buf";

// A child process with --port_file; SIGTERM and reaped on destruction.
class Process {
 public:
  Process(std::vector<std::string> args, const std::string& port_file) {
    pid_ = fork();
    if (pid_ == 0) {
      std::vector<char*> argv;
      for (std::string& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    for (int i = 0; i < 300 && port_ == 0; ++i) {
      std::ifstream in(port_file);
      if (!(in >> port_)) port_ = 0;
      if (port_ == 0) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  // SIGTERM, then the exit code (-1 when killed by a signal).
  int Stop() {
    if (pid_ <= 0) return -1;
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  ~Process() { Stop(); }
  int port() const { return port_; }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
};

std::string JsonFloat(float v) {
  if (std::isinf(v)) return v > 0 ? "\"Infinity\"" : "\"-Infinity\"";
  return absl::StrCat(v);
}

TEST(SlamServiceBinaryTest, DocumentedBufCurlCallsWork) {
  if (access(kBuf, X_OK) != 0) GTEST_SKIP() << "buf not installed (scripts/setup.sh)";
  const std::string dir = MakeTempDir();
  Process map({SIGNMAP_MAP_SERVICE_BINARY, "--listen_address=127.0.0.1:0",
               "--port_file=" + dir + "/map.port", "--db_path=" + dir + "/map.db"},
              dir + "/map.port");
  ASSERT_GT(map.port(), 0);
  Process slam({SIGNMAP_SLAM_SERVICE_BINARY, "--listen_address=127.0.0.1:0",
                "--port_file=" + dir + "/slam.port",
                absl::StrCat("--map_service_address=127.0.0.1:", map.port()),
                "--vocabulary_path=" SIGNMAP_SOURCE_DIR "/libs/vslam/data/sim_orb_k8_l4.bowv"},
               dir + "/slam.port");
  ASSERT_GT(slam.port(), 0);
  const std::string curl =
      absl::StrCat(kBuf, " curl --protocol grpc --http2-prior-knowledge --timeout 20s ");
  const std::string slam_url =
      absl::StrCat("http://127.0.0.1:", slam.port(), "/signmap.v1.SlamService/");

  const signmap::sim::World world = signmap::sim::BuiltinWorld("hotel5").value();
  const signmap::LaserScan scan =
      signmap::sim::LaserSimulator::Create(world, {}).value().Scan(world.start, 0, 0);
  const std::string laser = absl::StrCat(
      "{\"angleMinRad\": ", scan.angle_min_rad, ", \"angleMaxRad\": ", scan.angle_max_rad,
      ", \"angleIncrementRad\": ", scan.angle_increment_rad, ", \"rangeMinM\": ", scan.range_min_m,
      ", \"rangeMaxM\": ", scan.range_max_m, "}");
  ASSERT_TRUE(WriteFile(dir + "/create.json",
                        absl::StrCat("{\"sessionId\": \"hotel-run-1\", \"session\": {\"robotId\": "
                                     "\"robot-7\", \"mode\": \"SESSION_MODE_MAPPING\", \"map\": "
                                     "\"maps/hotel5\", \"laser\": ",
                                     laser, "}}")));
  auto r = RunCommand(curl + "-d @" + dir + "/create.json " + slam_url + "CreateSession");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("\"name\": \"sessions/hotel-run-1\""));

  std::string ranges;
  for (float v : scan.ranges_m) absl::StrAppend(&ranges, ranges.empty() ? "" : ", ", JsonFloat(v));
  const std::string track = absl::StrCat(
      "{\"session\": \"sessions/hotel-run-1\", \"odometry\": {\"stamp\": "
      "\"2026-01-01T00:00:00Z\", \"pose\": {\"xM\": 0.75}}}\n",
      "{\"scan\": {\"stamp\": \"2026-01-01T00:00:00Z\", \"rangesM\": [", ranges, "]}}\n",
      "{\"scan\": {\"stamp\": \"2026-01-01T00:00:00.100Z\", \"rangesM\": [1.2]}}\n");
  ASSERT_TRUE(WriteFile(dir + "/track.json", track));
  r = RunCommand(curl + "-d @" + dir + "/track.json " + slam_url + "Track");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("\"scanResult\""));
  EXPECT_THAT(r.output, HasSubstr("PLACE_TYPE_CORRIDOR_END"));  // 0.75 m from the end wall
  EXPECT_THAT(r.output, HasSubstr("scan.ranges_m: 1 beams, the session's laser has 400"));
  EXPECT_THAT(r.output, HasSubstr("\"streamEnd\""));

  r = RunCommand(curl + "-d '{\"name\": \"sessions/hotel-run-1\", \"includePgm\": true}' " +
                 slam_url + "GetOccupancyGrid");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("\"resolutionM\": 0.05"));
  EXPECT_THAT(r.output, HasSubstr("\"pgm\": \"UDUK"));  // base64 of "P5\n"
  r = RunCommand(curl + "-d '{\"name\": \"sessions/hotel-run-1\"}' " + slam_url + "DeleteSession");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("\"gridVersion\": \"1\""));
  r = RunCommand(
      curl + "-d '{\"parent\": \"maps/hotel5\"}' " +
      absl::StrCat("http://127.0.0.1:", map.port(), "/signmap.v1.MapService/GetOccupancyGrid"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("\"version\": \"1\""));
  // A session with a camera (docs/slam-service.md), PNG frames in the stream.
  ASSERT_TRUE(WriteFile(
      dir + "/create_camera.json",
      absl::StrCat("{\"sessionId\": \"hotel-cam-1\", \"session\": {\"robotId\": \"robot-9\", "
                   "\"mode\": \"SESSION_MODE_MAPPING\", \"map\": \"maps/hotel5\", \"laser\": ",
                   laser,
                   ", \"camera\": {\"widthPx\": 640, \"heightPx\": 480, \"fxPx\": 525, "
                   "\"fyPx\": 525, \"cxPx\": 319.5, \"cyPx\": 239.5, \"mount\": {\"position\": "
                   "{\"xM\": 0.1, \"zM\": 1.2}, \"orientation\": {\"w\": 0.5, \"x\": -0.5, "
                   "\"y\": 0.5, \"z\": -0.5}}}}}")));
  r = RunCommand(curl + "-d @" + dir + "/create_camera.json " + slam_url + "CreateSession");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("\"fxPx\": 525"));
  cv::Mat texture(480, 640, CV_8UC1), small(240, 320, CV_8UC1);
  cv::randu(texture, 0, 255);
  cv::randu(small, 0, 255);
  std::vector<uchar> png, small_png;
  cv::imencode(".png", texture, png);
  cv::imencode(".png", small, small_png);
  const std::string png64 = absl::Base64Escape(std::string(png.begin(), png.end()));
  const std::string small64 =
      absl::Base64Escape(std::string(small_png.begin(), small_png.end()));
  ASSERT_TRUE(WriteFile(
      dir + "/track_camera.json",
      absl::StrCat("{\"session\": \"sessions/hotel-cam-1\", \"odometry\": {\"stamp\": "
                   "\"2026-01-01T00:00:00Z\", \"pose\": {\"xM\": 0.75}}}\n",
                   "{\"cameraFrame\": {\"stamp\": \"2026-01-01T00:00:00Z\", \"image\": "
                   "{\"content\": \"",
                   png64, "\"}}}\n",
                   "{\"cameraFrame\": {\"stamp\": \"2026-01-01T00:00:00.100Z\", \"image\": "
                   "{\"content\": \"",
                   small64, "\"}}}\n")));
  r = RunCommand(curl + "-d @" + dir + "/track_camera.json " + slam_url + "Track");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("\"cameraResult\""));
  EXPECT_THAT(r.output, HasSubstr("TRACKING_STATE_INITIALIZING"));
  EXPECT_THAT(r.output, HasSubstr("camera_frame.image: 320 x 240 px, the session's camera is "
                                  "640 x 480 px"));
  r = RunCommand(curl +
                 "-d '{\"name\": \"sessions/hotel-cam-1\", \"source\": "
                 "\"TRAJECTORY_SOURCE_CAMERA\"}' " +
                 slam_url + "GetTrajectory");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("\"cameraPose\""));
  ASSERT_TRUE(WriteFile(dir + "/place.json",
                        absl::StrCat("{\"name\": \"sessions/hotel-cam-1\", \"maxResults\": 3, "
                                     "\"image\": {\"content\": \"",
                                     png64, "\"}}")));
  r = RunCommand(curl + "-d @" + dir + "/place.json " + slam_url + "RecognizePlace");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("\"featureCount\""));
  r = RunCommand(curl + "-d '{\"name\": \"sessions/hotel-cam-1\"}' " + slam_url +
                 "DeleteSession");
  ASSERT_EQ(r.exit_code, 0) << r.output;

  // Bad input: a clear INVALID_ARGUMENT naming the field.
  r = RunCommand(curl +
                 "-d '{\"sessionId\": \"x\", \"session\": {\"robotId\": \"r\", \"mode\": "
                 "\"SESSION_MODE_MAPPING\", \"map\": \"maps/hotel5\", \"laser\": "
                 "{\"angleIncrementRad\": 0}}}' " +
                 slam_url + "CreateSession");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("session.laser.angle_increment_rad: must be"));
  EXPECT_EQ(slam.Stop(), 0);
  EXPECT_EQ(map.Stop(), 0);
  RemoveTree(dir);
}

// A bad value of --camera_loop_closing (or its environment mirror) stops the
// server at start with exit code 1 and a message naming the flag.
TEST(SlamServiceBinaryTest, BadCameraLoopClosingValueExitsNamingTheFlag) {
  const std::string binary = SIGNMAP_SLAM_SERVICE_BINARY;
  auto r = RunCommand(binary + " --listen_address=127.0.0.1:0 --camera_loop_closing=maybe 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("\"maybe\" is not a valid bool value for --camera_loop_closing"));
  r = RunCommand("SIGNMAP_CAMERA_LOOP_CLOSING=sometimes " + binary +
                 " --listen_address=127.0.0.1:0 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("environment SIGNMAP_CAMERA_LOOP_CLOSING: \"sometimes\""));
  r = RunCommand(binary + " --help 2>&1");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("camera_loop_closing"));
}

}  // namespace
