// demo_robot_test: the demo robot's mission against the real service
// binaries (started here on 127.0.0.1 with OS-chosen ports and a temporary
// SQLite map), on a shortened hotel5 corridor (9.5 m of mapping around room
// 512), checked against the simulator's truth: room 512's plate and door
// found, localization error small, the robot ends in front of the true door.
// Needs the PP-OCR models like ocr_service_binary_test (skips without them).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "clients/demo_robot/mission.h"
#include "gtest/gtest.h"
#include "services/runtime/testing/test_support.h"

namespace {

using signmap::runtime::test_support::MakeTempDir;
using signmap::runtime::test_support::RemoveTree;

// A child process with --port_file; SIGTERM and reaped on destruction.
class Process {
 public:
  Process(std::vector<std::string> args, const std::string& port_file, int wait_s) {
    pid_ = fork();
    if (pid_ == 0) {
      std::vector<char*> argv;
      for (std::string& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    for (int i = 0; i < wait_s * 10 && port_ == 0; ++i) {
      std::ifstream in(port_file);
      if (!(in >> port_)) port_ = 0;
      if (port_ == 0) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  ~Process() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
  std::string address() const { return absl::StrCat("127.0.0.1:", port_); }
  int port() const { return port_; }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
};

bool ModelsPresent() {
  const char* env = std::getenv("SIGNMAP_MODEL_DIR");
  const char* home = std::getenv("HOME");
  const std::string dir = env ? env : (home ? std::string(home) + "/.cache/signmap/models" : "");
  return !dir.empty() && access((dir + "/ppocr_det_v4.onnx").c_str(), R_OK) == 0;
}

TEST(DemoRobotTest, FindsRoom512LocalizesAndDrivesThereOnAShortCorridor) {
  if (!ModelsPresent()) GTEST_SKIP() << "PP-OCR models not installed (scripts/setup.sh)";
  const std::string dir = MakeTempDir();
  Process map({SIGNMAP_MAP_SERVICE_BINARY, "--listen_address=127.0.0.1:0",
               "--port_file=" + dir + "/map.port", "--db_path=" + dir + "/map.db"},
              dir + "/map.port", 30);
  ASSERT_GT(map.port(), 0);
  Process slam({SIGNMAP_SLAM_SERVICE_BINARY, "--listen_address=127.0.0.1:0",
                "--port_file=" + dir + "/slam.port", "--map_service_address=" + map.address()},
               dir + "/slam.port", 30);
  ASSERT_GT(slam.port(), 0);
  Process ocr({SIGNMAP_OCR_SERVICE_BINARY, "--listen_address=127.0.0.1:0",
               "--port_file=" + dir + "/ocr.port", "--workers=2"},
              dir + "/ocr.port", 120);
  ASSERT_GT(ocr.port(), 0);

  signmap::demo_robot::MissionOptions o;
  o.ocr_address = ocr.address();
  o.map_address = map.address();
  o.slam_address = slam.address();
  o.world = "hotel5";
  o.map_id = "hotel5-short";
  // Room 512: door at (16.5, -0.925), plate 0.75 m west of it.
  o.use_world_start = false;
  o.mapping_start = {11.0, 0.0, 0.0};
  o.mapping_waypoints = {{20.5, 0.0}};
  o.queries = {"room 512"};
  o.goal_query = "room 512";
  // Start west of the goal facing away from it; guess 0.2 m / 3° off.
  o.localization_start = {12.5, 0.3, M_PI};
  o.initial_guess_error = {0.15, -0.12, 0.05};
  absl::StatusOr<signmap::demo_robot::MissionResult> r = signmap::demo_robot::RunMission(o);
  ASSERT_TRUE(r.ok()) << r.status();
  std::cout << signmap::demo_robot::FormatSummary(o, *r);

  const auto& m = r->mapping;
  EXPECT_GT(m.scans, 150);
  EXPECT_GT(m.observations, 5);
  EXPECT_GT(m.grid_version, 0);
  EXPECT_LT(m.ate_rmse_m, 0.15);
  ASSERT_EQ(r->queries.size(), 1u);
  const auto& q = r->queries[0];
  ASSERT_TRUE(q.found);
  ASSERT_TRUE(q.has_truth);
  EXPECT_EQ(q.truth_door_id, "d512");
  EXPECT_LT(q.plate_error_m, 0.5) << q.text;
  EXPECT_TRUE(q.door_from_events);
  EXPECT_LT(q.door_error_m, 0.5);

  const auto& n = r->navigation;
  EXPECT_LT(n.settled_error_m, 0.15);
  ASSERT_TRUE(n.planned) << n.plan_error;
  EXPECT_TRUE(n.reached);
  EXPECT_LT(n.track_rmse_m, 0.15);
  EXPECT_LT(n.final_to_true_goal_m, 0.5);
  EXPECT_LT(n.final_to_true_door_m, o.goal_standoff_m + 0.5);
  RemoveTree(dir);
}

}  // namespace
