#include "libs/datasets/carmen_log.h"

#include <cmath>

#include "libs/datasets/test_util.h"

namespace signmap::datasets {
namespace {

using ::signmap::datasets::testing::StatusIs;
using ::signmap::datasets::testing::TempDir;
using ::testing::SizeIs;

// 180 readings: beam 0 = 1.5 m, beam 1 = 50 m (max range), the rest 2 m.
std::string Flaser(double x, double y, double theta, double stamp) {
  std::string line = "FLASER 180 1.5 50";
  for (int i = 2; i < 180; ++i) line += " 2";
  const std::string pose =
      std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(theta);
  return line + " " + pose + " " + pose + " " + std::to_string(stamp) + " pippo " +
         std::to_string(stamp) + "\n";
}

TEST(CarmenLogTest, ConvertsFlaserOdomAndParams) {
  TempDir tmp;
  const std::string path =
      tmp.Write("a.log",
                "# message formats defined: PARAM SYNC ODOM FLASER\n"
                "PARAM robot_front_laser_max 50 nohost 0\n"
                "ODOM 0 0 0 0.3 0.1 0 0.5 pippo 0.5\n" +
                    Flaser(1.0, 0.0, 0.0, 1.0) +
                    "ODOM 1 0 0 0 0 0 0 pippo 0\n"  // reset to the corrected pose
                    "NEFF 30\n"
                    "ODOM 1.5 0.1 0.2 0 0 0 1.2 pippo 1.2\n"
                    "ODOM 2 0.2 0.3 0 0 0 1.4 pippo 1.4\n" +
                    Flaser(2.1, 0.2, 0.3, 1.5));
  const auto log = ReadCarmenLog(path);
  ASSERT_TRUE(log.ok()) << log.status();
  ASSERT_THAT(log->scans, SizeIs(2));
  ASSERT_THAT(log->odometry, SizeIs(4));
  EXPECT_EQ(log->params.at("robot_front_laser_max"), "50");
  EXPECT_EQ(log->skipped_messages.at("NEFF"), 1);

  const CarmenScan& s = log->scans[0];
  EXPECT_EQ(s.line, 4);
  EXPECT_DOUBLE_EQ(s.scan.stamp_s, 1.0);
  EXPECT_DOUBLE_EQ(s.pose_world_base.x_m, 1.0);
  ASSERT_THAT(s.scan.ranges_m, SizeIs(180));
  EXPECT_FLOAT_EQ(s.scan.ranges_m[0], 1.5f);
  EXPECT_TRUE(std::isinf(s.scan.ranges_m[1]) && s.scan.ranges_m[1] > 0);  // REP-117 no return
  EXPECT_DOUBLE_EQ(s.scan.angle_min_rad, -M_PI / 2);
  EXPECT_DOUBLE_EQ(s.scan.angle_increment_rad, M_PI / 180);
  EXPECT_DOUBLE_EQ(s.scan.range_max_m, 50.0);
  EXPECT_EQ(s.odometry_before, 1u);
  EXPECT_DOUBLE_EQ(log->odometry[0].linear_velocity_m_s, 0.3);
  EXPECT_DOUBLE_EQ(log->odometry[0].angular_velocity_rad_s, 0.1);

  // Increment = inv(corrected_0) ∘ last ODOM before scan 1 = (1, 0.2, 0.3).
  const auto inc = OdometryIncrements(*log);
  ASSERT_THAT(inc, SizeIs(1));
  EXPECT_NEAR(inc[0].x_m, 1.0, 1e-9);
  EXPECT_NEAR(inc[0].y_m, 0.2, 1e-9);
  EXPECT_NEAR(inc[0].yaw_rad, 0.3, 1e-9);
}

TEST(CarmenLogTest, BeamGeometryFollowsCarmen) {
  TempDir tmp;
  std::string line = "FLASER 361";
  for (int i = 0; i < 361; ++i) line += " 0";  // 0 = measurement error
  line += " 0 0 0 0 0 0 5 host 5\n";
  const auto log = ReadCarmenLog(tmp.Write("b.log", line));
  ASSERT_TRUE(log.ok()) << log.status();
  const LaserScan& scan = log->scans[0].scan;
  EXPECT_DOUBLE_EQ(scan.angle_increment_rad, M_PI / 360);
  EXPECT_NEAR(scan.angle_max_rad, M_PI / 2, 1e-12);
  EXPECT_TRUE(std::isnan(scan.ranges_m[0]));
}

TEST(CarmenLogTest, MalformedLinesNameFileLineAndField) {
  TempDir tmp;
  std::string short_scan = Flaser(0, 0, 0, 1);
  short_scan = short_scan.substr(0, short_scan.size() - 20) + "\n";  // truncated line
  EXPECT_THAT(ReadCarmenLog(tmp.Write("a.log", "ODOM 0 0 0 0 0 0 0 h 0\n" + short_scan)),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "a.log:2: FLASER: expected 191 fields for 180 readings"));
  std::string nan_scan = Flaser(0, 0, 0, 1);
  nan_scan.replace(nan_scan.find(" 1.5 "), 5, " nan ");
  EXPECT_THAT(ReadCarmenLog(tmp.Write("b.log", nan_scan)),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "b.log:1: FLASER range[0]: expected a finite number, got 'nan'"));
  EXPECT_THAT(ReadCarmenLog(tmp.Write("c.log", "FLASER 99999999 1 2\n")),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "c.log:1: FLASER num_readings: 99999999 is outside [1, 10000]"));
  EXPECT_THAT(ReadCarmenLog(tmp.Write("d.log", "FLASER -3\n")),
              StatusIs(absl::StatusCode::kInvalidArgument, "d.log:1: FLASER num_readings"));
  EXPECT_THAT(
      ReadCarmenLog(tmp.Write("e.log", "ODOM 0 0 x 0 0 0 1 h 1\n")),
      StatusIs(absl::StatusCode::kInvalidArgument, "e.log:1: ODOM theta: expected a number"));
  EXPECT_THAT(ReadCarmenLog(tmp.Write("f.log", "ODOM 0 0 0 0 0 0 1\n")),
              StatusIs(absl::StatusCode::kInvalidArgument, "f.log:1: ODOM: expected 10 fields"));
  EXPECT_THAT(ReadCarmenLog(tmp.Path("missing.log.gz")),
              StatusIs(absl::StatusCode::kNotFound, "missing.log.gz"));
  CarmenReadOptions bad;
  bad.max_range_m = 0.0;
  EXPECT_THAT(ParseCarmenLog("", "x", bad),
              StatusIs(absl::StatusCode::kInvalidArgument, "max_range_m"));
}

TEST(CarmenLogTest, EmptyLogIsEmpty) {
  const auto log = ParseCarmenLog("", "empty");
  ASSERT_TRUE(log.ok());
  EXPECT_THAT(log->scans, SizeIs(0));
  EXPECT_THAT(OdometryIncrements(*log), SizeIs(0));
}

TEST(CarmenCorrectedTest, ReadsRealLogs) {
  SIGNMAP_REQUIRE_SHARED_DATA(dir, "carmen_corrected");
  struct Expected {
    const char* name;
    size_t scans;
    size_t beams;
  };
  // Counts from the folder's README (GMapping-processed logs).
  for (const Expected& e :
       {Expected{"intel", 910, 180}, Expected{"aces", 440, 180}, Expected{"csail", 406, 361},
        Expected{"freiburg-079", 4791, 360}, Expected{"infinite-corridor", 1941, 180}}) {
    SCOPED_TRACE(e.name);
    const auto log = ReadCarmenLog(dir + "/" + e.name + "-corrected.log.gz");
    ASSERT_TRUE(log.ok()) << log.status();
    EXPECT_THAT(log->scans, SizeIs(e.scans));
    EXPECT_THAT(log->scans.front().scan.ranges_m, SizeIs(e.beams));
    EXPECT_THAT(OdometryIncrements(*log), SizeIs(e.scans - 1));
    // Consecutive GMapping scans are a few tens of cm apart at most.
    for (const Pose2D& inc : OdometryIncrements(*log)) {
      ASSERT_LT(std::hypot(inc.x_m, inc.y_m), 3.0);
    }
  }
  const auto aces = ReadCarmenLog(dir + "/aces-corrected.log.gz");
  ASSERT_TRUE(aces.ok());
  const CarmenScan& first = aces->scans.front();
  EXPECT_DOUBLE_EQ(first.pose_world_base.x_m, 0.89706);
  EXPECT_DOUBLE_EQ(first.pose_world_base.y_m, -0.180771);
  EXPECT_DOUBLE_EQ(first.pose_world_base.yaw_rad, -0.454003);
  EXPECT_DOUBLE_EQ(first.scan.stamp_s, 21.0199);
  EXPECT_FLOAT_EQ(first.scan.ranges_m[0], 6.66f);
  EXPECT_EQ(aces->skipped_messages.at("NEFF"), 440);
  EXPECT_THAT(aces->odometry, SizeIs(7814));
  // ACES marks "no return" with exactly 50 m: 620 such beams over the log.
  size_t no_return = 0;
  for (const auto& s : aces->scans) {
    for (const float r : s.scan.ranges_m) no_return += std::isinf(r) && r > 0;
  }
  EXPECT_EQ(no_return, 620u);
}

}  // namespace
}  // namespace signmap::datasets
