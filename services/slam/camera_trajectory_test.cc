// KeyframeAnchoredTrajectory on a hand-made vslam::Map: past frames follow
// their keyframe when it moves (as after a loop closure), frames without an
// anchor stay as reported, a keyframe that leaves the map hands its frames
// to its neighbour without moving them, and a map reset freezes them.
#include "services/slam/camera_trajectory.h"

#include <cmath>

#include "gtest/gtest.h"

namespace signmap::slam_service {
namespace {

Eigen::Isometry3d Pose(double x, double y, double yaw_rad) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() << x, y, 0.0;
  return T;
}

void AddKeyframe(vslam::Map* map, int64_t id, const Eigen::Isometry3d& T_vmap_kf) {
  vslam::KeyFrame kf;
  kf.id = id;
  kf.T_cw = T_vmap_kf.inverse();
  ASSERT_TRUE(map->InsertKeyFrame(std::move(kf)).ok());
}

void ExpectNear(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tol = 1e-9) {
  EXPECT_TRUE(a.isApprox(b, tol)) << "\n" << a.matrix() << "\nvs\n" << b.matrix();
}

class CameraStreamTrajectoryTest : public ::testing::Test {
 protected:
  // base_link → camera: 0.2 m forward, 0.3 m up, optical axis forward.
  CameraStreamTrajectoryTest() : traj_(Mount()) {}
  static Eigen::Isometry3d Mount() {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    T.translation() << 0.2, 0.0, 0.3;
    return T;
  }
  // Appends a frame at T_vmap_camera anchored on `anchor`.
  int64_t Add(int64_t stamp_ns, const Eigen::Isometry3d& T_vmap_camera, int64_t anchor,
              bool keyframe = false) {
    CameraTrajectoryEntry e;
    e.stamp_ns = stamp_ns;
    e.T_map_camera = T_map_vmap_ * T_vmap_camera;
    e.T_map_base = e.T_map_camera * Mount().inverse();
    e.ok = anchor >= 0;
    e.keyframe = keyframe;
    return traj_.Append(e, T_vmap_camera, anchor, map_);
  }
  Eigen::Isometry3d At(int64_t i) const { return traj_.Entry(i, map_, T_map_vmap_).T_map_camera; }

  const Eigen::Isometry3d T_map_vmap_ = Pose(1.0, -2.0, 0.4);
  vslam::Map map_;
  KeyframeAnchoredTrajectory traj_;
};

TEST_F(CameraStreamTrajectoryTest, PastFramesFollowTheirKeyframe) {
  AddKeyframe(&map_, 0, Pose(0, 0, 0));
  AddKeyframe(&map_, 1, Pose(2, 0, 0.1));
  const Eigen::Isometry3d f0 = Pose(-0.5, 0, 0), f1 = Pose(1.0, 0.1, 0.05),
                          f2 = Pose(2.5, 0.2, 0.12);
  Add(100, f0, -1);  // before an initialization: no anchor
  Add(200, f1, 0);
  Add(300, f2, 1);
  traj_.Sync(map_, false);
  ExpectNear(At(0), T_map_vmap_ * f0);
  ExpectNear(At(1), T_map_vmap_ * f1);
  ExpectNear(At(2), T_map_vmap_ * f2);

  // A loop correction moves keyframe 1 by C (in vmap): its frame moves by C.
  const Eigen::Isometry3d C = Pose(-0.3, 0.2, -0.05);
  map_.keyframe(1)->T_cw = (C * Pose(2, 0, 0.1)).inverse();
  traj_.Sync(map_, false);
  ExpectNear(At(0), T_map_vmap_ * f0);
  ExpectNear(At(1), T_map_vmap_ * f1);
  ExpectNear(At(2), T_map_vmap_ * C * f2);
  const CameraTrajectoryEntry e = traj_.Entry(2, map_, T_map_vmap_);
  ExpectNear(e.T_map_base, T_map_vmap_ * C * f2 * Mount().inverse());
  EXPECT_EQ(e.stamp_ns, 300);
  EXPECT_TRUE(e.ok);
  EXPECT_EQ(traj_.size(), 3);
  EXPECT_EQ(traj_.last_anchor_keyframe(), 1);
}

TEST_F(CameraStreamTrajectoryTest, AFrameThatMadeAKeyframeIsTheKeyframe) {
  AddKeyframe(&map_, 0, Pose(0, 0, 0));
  Add(100, Pose(0.1, 0, 0), -1);  // the initialization's reference frame
  Add(200, Pose(0.5, 0, 0), -1);
  Add(300, Pose(1.0, 0, 0), -1, /*keyframe=*/true);
  AddKeyframe(&map_, 5, Pose(1.02, 0.01, 0));  // refined by the initialization
  ASSERT_EQ(traj_.IndexOfStamp(100), 0);
  ASSERT_EQ(traj_.IndexOfStamp(300), 2);
  EXPECT_FALSE(traj_.IndexOfStamp(250).has_value());
  traj_.AnchorOnKeyframe(0, 0, map_);
  traj_.AnchorOnKeyframe(2, 5, map_);
  traj_.AnchorOnKeyframe(1, 99, map_);  // not in the map: ignored
  ExpectNear(At(0), T_map_vmap_ * Pose(0, 0, 0));
  ExpectNear(At(1), T_map_vmap_ * Pose(0.5, 0, 0));
  ExpectNear(At(2), T_map_vmap_ * Pose(1.02, 0.01, 0));
  EXPECT_EQ(traj_.keyframe_index(), (std::vector<int64_t>{0, 2}));
  EXPECT_TRUE(traj_.Entry(0, map_, T_map_vmap_).keyframe);
}

TEST_F(CameraStreamTrajectoryTest, AKeyframeLeavingHandsItsFramesOnWithoutMovingThem) {
  AddKeyframe(&map_, 3, Pose(0, 0, 0));
  AddKeyframe(&map_, 4, Pose(1, 0, 0));
  AddKeyframe(&map_, 7, Pose(2, 0, 0));
  const Eigen::Isometry3d f = Pose(1.3, 0.1, 0.02);
  Add(100, f, 4);
  // Keyframe 4 is moved, then removed: the frame stays where it was last.
  const Eigen::Isometry3d moved = Pose(1.1, 0.05, 0.01);
  map_.keyframe(4)->T_cw = moved.inverse();
  traj_.Sync(map_, false);
  const Eigen::Isometry3d before = At(0);
  ExpectNear(before, T_map_vmap_ * moved * Pose(1, 0, 0).inverse() * f);
  map_.mutable_keyframes().erase(4);
  traj_.Sync(map_, false);
  ExpectNear(At(0), before);
  EXPECT_EQ(traj_.last_anchor_keyframe(), 3);  // the nearest id (7 is farther)
  // It now follows keyframe 3.
  const Eigen::Isometry3d C = Pose(0.0, 0.4, 0.0);
  map_.keyframe(3)->T_cw = C.inverse();
  traj_.Sync(map_, false);
  ExpectNear(At(0), T_map_vmap_ * C * T_map_vmap_.inverse() * before);
}

TEST_F(CameraStreamTrajectoryTest, AMapResetFreezesThePoses) {
  AddKeyframe(&map_, 0, Pose(0, 0, 0));
  Add(100, Pose(0.4, 0, 0), 0);
  Add(200, Pose(0.8, 0, 0), 0);
  const Eigen::Isometry3d before = At(1);
  map_.Clear();
  AddKeyframe(&map_, 1, Pose(5, 5, 1));  // a new map: unrelated to the old one
  traj_.Sync(map_, /*map_reset=*/true);
  ExpectNear(At(1), before);
  EXPECT_EQ(traj_.last_anchor_keyframe(), -1);
  map_.keyframe(1)->T_cw = Pose(6, 6, 1).inverse();
  traj_.Sync(map_, false);
  ExpectNear(At(1), before);
  ExpectNear(At(0), T_map_vmap_ * Pose(0.4, 0, 0));
}

}  // namespace
}  // namespace signmap::slam_service
