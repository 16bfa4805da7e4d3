#include "libs/datasets/trajectory_io.h"

#include "libs/datasets/test_util.h"

namespace signmap::datasets {
namespace {

using ::signmap::datasets::testing::IsOkAndHolds;
using ::signmap::datasets::testing::StatusIs;
using ::signmap::datasets::testing::TempDir;
using ::testing::SizeIs;

TEST(TumTrajectoryTest, ReadsCommentsWhitespaceAndCrlf) {
  TempDir tmp;
  const std::string path =
      tmp.Write("t.txt",
                "# ground truth\r\n"
                "1305031225.9334 1.3357 0.6698 1.6180 0.6504 0.6012 -0.3056 -0.3496\r\n"
                "\r\n"
                "1305031225.9434\t1 2 3   0 0 0 1\r\n");
  const auto poses = ReadTumTrajectory(path);
  ASSERT_TRUE(poses.ok()) << poses.status();
  ASSERT_THAT(*poses, SizeIs(2));
  EXPECT_DOUBLE_EQ((*poses)[0].stamp_s, 1305031225.9334);
  EXPECT_DOUBLE_EQ((*poses)[0].position_m.x(), 1.3357);
  EXPECT_NEAR((*poses)[0].orientation.w(), -0.3496, 1e-3);  // w is the last column
  EXPECT_NEAR((*poses)[0].orientation.norm(), 1.0, 1e-12);  // normalised
  EXPECT_TRUE((*poses)[1].T_world_sensor().translation().isApprox(Eigen::Vector3d(1, 2, 3)));
}

TEST(TumTrajectoryTest, EmptyFileGivesNoPoses) {
  TempDir tmp;
  EXPECT_THAT(ReadTumTrajectory(tmp.Write("e.txt", "# nothing\n")), IsOkAndHolds(SizeIs(0)));
}

TEST(TumTrajectoryTest, MalformedLinesNameFileLineAndField) {
  TempDir tmp;
  EXPECT_THAT(ReadTumTrajectory(tmp.Write("a.txt", "1 2 3 4 0 0 0\n")),
              StatusIs(absl::StatusCode::kInvalidArgument, "a.txt:1: expected 8 fields"));
  EXPECT_THAT(ReadTumTrajectory(tmp.Write("b.txt", "# c\n1 0 nan 0 0 0 0 1\n")),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "b.txt:2: ty: expected a finite number, got 'nan'"));
  EXPECT_THAT(
      ReadTumTrajectory(tmp.Write("c.txt", "1 0 0 0 0 0 0 0\n")),
      StatusIs(absl::StatusCode::kInvalidArgument, "c.txt:1: qx qy qz qw: quaternion norm 0"));
  EXPECT_THAT(
      ReadTumTrajectory(tmp.Write("d.txt", "2 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n")),
      StatusIs(absl::StatusCode::kInvalidArgument, "d.txt:2: timestamp: 1 decreases (previous 2)"));
  EXPECT_THAT(ReadTumTrajectory(tmp.Write("e.txt", "1 0 0 0 0 0 0 1\n2 0 0 0 0 0")),  // truncated
              StatusIs(absl::StatusCode::kInvalidArgument, "e.txt:2: expected 8 fields"));
  EXPECT_THAT(ReadTumTrajectory(tmp.Path("missing.txt")),
              StatusIs(absl::StatusCode::kNotFound, "missing.txt"));
}

TEST(TumTrajectoryTest, WriteThenReadIsLossless) {
  TempDir tmp;
  std::vector<StampedPose3D> poses(3);
  for (int i = 0; i < 3; ++i) {
    poses[i].stamp_s = 1305031229.528748 + 0.033 * i;
    poses[i].position_m = {0.1 * i, -1.0 / 3.0, 2.5e-7};
    poses[i].orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d::UnitZ()));
  }
  ASSERT_TRUE(WriteTumTrajectory(tmp.Path("t.txt"), poses).ok());
  const auto back = ReadTumTrajectory(tmp.Path("t.txt"));
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_THAT(*back, SizeIs(3));
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ((*back)[i].stamp_s, poses[i].stamp_s);
    EXPECT_EQ((*back)[i].position_m, poses[i].position_m);
    EXPECT_TRUE((*back)[i].orientation.coeffs().isApprox(poses[i].orientation.coeffs(), 1e-15));
  }
  poses[1].position_m.x() = std::nan("");
  EXPECT_THAT(WriteTumTrajectory(tmp.Path("bad.txt"), poses),
              StatusIs(absl::StatusCode::kInvalidArgument, "pose 1: field tx is not finite"));
}

TEST(KittiPosesTest, ReadWriteRoundTripAndErrors) {
  TempDir tmp;
  std::vector<KittiPose> poses(2, KittiPose::Zero());
  poses[0].leftCols<3>() = Eigen::Matrix3d::Identity();
  poses[1].leftCols<3>() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()).toRotationMatrix();
  poses[1].col(3) << 1.5, -0.25, 12.125;
  ASSERT_TRUE(WriteKittiPoses(tmp.Path("k.txt"), poses).ok());
  const auto back = ReadKittiPoses(tmp.Path("k.txt"));
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_THAT(*back, SizeIs(2));
  EXPECT_EQ((*back)[1], poses[1]);

  EXPECT_THAT(ReadKittiPoses(tmp.Write("a.txt", "1 0 0 0 0 1 0 0 0 0 1\n")),
              StatusIs(absl::StatusCode::kInvalidArgument, "a.txt:1: expected 12 numbers"));
  EXPECT_THAT(ReadKittiPoses(tmp.Write("b.txt", "1 0 0 0 0 1 0 0 0 0 1 inf\n")),
              StatusIs(absl::StatusCode::kInvalidArgument, "b.txt:1: r3c4: expected a finite"));
  EXPECT_THAT(ReadKittiPoses(tmp.Write("c.txt", "1 0 0 0 0 2 0 0 0 0 1 0\n")),
              StatusIs(absl::StatusCode::kInvalidArgument, "c.txt:1: R: not a rotation"));
}

TEST(TrajectoriesEvoTest, ReadsOfficialGroundTruthAndEstimates) {
  SIGNMAP_REQUIRE_SHARED_DATA(dir, "trajectories_evo");
  const auto xyz = ReadTumTrajectory(dir + "/freiburg1_xyz-groundtruth.txt");
  ASSERT_TRUE(xyz.ok()) << xyz.status();
  EXPECT_THAT(*xyz, SizeIs(3000));  // README: 3003 lines = 3 comments + 3000 poses
  // The official fr2_desk ground truth repeats one stamp (line 10863).
  const auto desk = ReadTumTrajectory(dir + "/fr2_desk_groundtruth.txt");
  ASSERT_TRUE(desk.ok()) << desk.status();
  EXPECT_THAT(*desk, SizeIs(20957));
  EXPECT_THAT(ReadTumTrajectory(dir + "/V102.txt"), IsOkAndHolds(SizeIs(807)));
  const auto rgbdslam = ReadTumTrajectory(dir + "/freiburg1_xyz-rgbdslam.txt");
  ASSERT_TRUE(rgbdslam.ok()) << rgbdslam.status();
  EXPECT_DOUBLE_EQ(rgbdslam->front().stamp_s, 1305031102.160407);
  EXPECT_DOUBLE_EQ(rgbdslam->front().position_m.x(), 1.344379);

  const auto kitti = ReadKittiPoses(dir + "/KITTI_00_gt.txt");
  ASSERT_TRUE(kitti.ok()) << kitti.status();
  EXPECT_THAT(*kitti, SizeIs(4541));
  EXPECT_NEAR((*kitti)[1](2, 3), 0.8586941, 1e-9);
  EXPECT_THAT(ReadKittiPoses(dir + "/KITTI_00_ORB.txt"), IsOkAndHolds(SizeIs(4541)));
}

}  // namespace
}  // namespace signmap::datasets
