// Smoke tests of the built `signmap` binary: exit codes, files, decodable PNGs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

namespace {

namespace fs = std::filesystem;

const std::string kSignmap = std::string(SIGNMAP_BINARY_DIR) + "/bin/signmap";

// Runs the CLI with `args`; returns the exit code, stdout in *out.
int RunCli(const std::string& args, std::string* out = nullptr) {
  const std::string log = ::testing::TempDir() + "/cli_stdout.txt";
  const std::string cmd = kSignmap + " " + args + " > " + log + " 2> " + log + ".err";
  const int rc = std::system(cmd.c_str());
  if (out) {
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    *out = ss.str();
  }
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string Dir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "/cli_" + name;
  fs::remove_all(d);
  return d;
}

TEST(CliTest, ListNamesTheBuiltinWorlds) {
  std::string out;
  ASSERT_EQ(RunCli("sim list", &out), 0);
  for (const char* w : {"hotel5", "office", "loop", "scenes"})
    EXPECT_THAT(out, ::testing::HasSubstr(w));
}

TEST(CliTest, RenderWritesDecodablePngs) {
  const std::string dir = Dir("render");
  std::string out;
  ASSERT_EQ(RunCli("sim render --world hotel5 --pose 2.0,0,0 --face-door --out " + dir, &out), 0)
      << out;
  const cv::Mat laser = cv::imread(dir + "/laser.png");
  ASSERT_FALSE(laser.empty());
  EXPECT_EQ(laser.cols, 800);
  const cv::Mat camera = cv::imread(dir + "/camera.png");
  ASSERT_FALSE(camera.empty());
  EXPECT_EQ(camera.cols, 640);
  EXPECT_EQ(camera.rows, 480);
}

TEST(CliTest, WorldYamlFileCanBeRendered) {
  const std::string dir = Dir("yaml");
  fs::create_directories(dir);
  ASSERT_EQ(RunCli("sim world --world office --out " + dir + "/office.yaml"), 0);
  ASSERT_EQ(RunCli("sim render --world " + dir + "/office.yaml --pose 18,0,1.57 --out " + dir), 0);
  EXPECT_FALSE(cv::imread(dir + "/laser.png").empty());
}

TEST(CliTest, DriveRecordsASmallDataSet) {
  const std::string dir = Dir("drive");
  ASSERT_EQ(RunCli("sim drive --world loop --out " + dir + " --max_frames 4 --quiet"), 0);
  for (const char* f :
       {"groundtruth.txt", "odometry.txt", "scans.txt", "plates.yaml", "camera.yaml", "rgb.txt"}) {
    EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
  }
  EXPECT_FALSE(cv::imread(dir + "/rgb/0.300000.png").empty());
}

TEST(CliTest, UsageErrorsExitWithTwo) {
  EXPECT_EQ(RunCli(""), 2);
  EXPECT_EQ(RunCli("sim"), 2);
  EXPECT_EQ(RunCli("sim fly"), 2);
  EXPECT_EQ(RunCli("sim render --world hotel5 --out /tmp/x"), 2);               // no --pose
  EXPECT_EQ(RunCli("sim render --world hotel5 --pose 1,2 --out /tmp/x"), 2);    // malformed
  EXPECT_EQ(RunCli("sim render --world hotel5 --pose 1,5,0 --out /tmp/x"), 2);  // inside a wall
  EXPECT_EQ(RunCli("sim drive --world hotel5 --out /tmp/x --colour red"), 2);
  EXPECT_EQ(RunCli("sim drive --world hotel5 --out /tmp/x --difficulty extreme"), 2);
  EXPECT_EQ(RunCli("sim world --world mars"), 1);  // a well-formed request that fails
}

}  // namespace
