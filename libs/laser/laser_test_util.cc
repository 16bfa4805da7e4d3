#include "libs/laser/laser_test_util.h"

#include <cmath>
#include <filesystem>

namespace signmap::laser::testing {

SimRun DriveTour(const sim::World& world, const sim::LaserOptions& laser_options,
                 const sim::RobotOptions& robot_options, double scan_period_s, double max_time_s) {
  SimRun run;
  const sim::LaserSimulator laser = sim::LaserSimulator::Create(world, laser_options).value();
  sim::DiffDriveRobot robot(world, robot_options, world.start);
  run.path.push_back({world.start.x_m, world.start.y_m});
  for (const Eigen::Vector2d& p : world.tour) run.path.push_back(p);
  sim::PathFollower follower(run.path);
  constexpr double kDt = 0.02;
  const int steps_per_scan = std::max(1, static_cast<int>(std::lround(scan_period_s / kDt)));
  uint64_t index = 0;
  for (int step = 0; !follower.done() && step * kDt < max_time_s; ++step) {
    if (step % steps_per_scan == 0) {
      run.scans.push_back(laser.Scan(robot.pose(), robot.time_s(), index++));
      run.truth.push_back(robot.pose());
      run.odom.push_back(robot.odometry().pose_odom_base);
      run.leg.push_back(follower.segment());
    }
    const sim::VelocityCommand cmd = follower.Update(robot.pose());
    robot.Step(cmd.linear_m_s, cmd.angular_rad_s, kDt);
  }
  return run;
}

namespace {

// Free distance from p along unit d, up to max_m, in 1 cm steps.
double FreeRun(const sim::World& w, const Eigen::Vector2d& p, const Eigen::Vector2d& d,
               double max_m) {
  for (double t = 0.01; t <= max_m; t += 0.01) {
    if (!sim::IsFree(w, p + t * d)) return t;
  }
  return max_m;
}

}  // namespace

PlaceClass TruePlaceClass(const sim::World& world, const Pose2D& pose,
                          const CorridorFeatureOptions& o) {
  const Eigen::Vector2d p(pose.x_m, pose.y_m);
  const Eigen::Vector2d heading(std::cos(pose.yaw_rad), std::sin(pose.yaw_rad));
  const sim::Space* space = nullptr;
  double best = -1;
  for (const sim::Space& s : world.spaces) {
    if (s.kind != sim::SpaceKind::kCorridor || !s.rect.Contains(p)) continue;
    const Eigen::Vector2d axis =
        s.rect.Width() >= s.rect.Height() ? Eigen::Vector2d(1, 0) : Eigen::Vector2d(0, 1);
    const double align = std::abs(axis.dot(heading));
    if (align > best) best = align, space = &s;
  }
  if (!space) return PlaceClass::kOpenArea;
  const sim::Rect& r = space->rect;
  const bool along_x = r.Width() >= r.Height();
  Eigen::Vector2d d = along_x ? Eigen::Vector2d(1, 0) : Eigen::Vector2d(0, 1);
  if (d.dot(heading) < 0) d = -d;
  const Eigen::Vector2d left(-d.y(), d.x());
  // Wall lines on each side, as distances from p along ±left.
  const double wall_l = along_x ? (left.y() > 0 ? r.y_max - p.y() : p.y() - r.y_min)
                                : (left.x() > 0 ? r.x_max - p.x() : p.x() - r.x_min);
  const double width = along_x ? r.Height() : r.Width();
  const double wall_r = width - wall_l;
  const double recess_max = o.expected_door_depth_m + o.door_depth_tolerance_m;
  bool junction = false, door = false;
  for (int side : {1, -1}) {
    const double wall = side > 0 ? wall_l : wall_r;
    const Eigen::Vector2d n = side * left;
    auto gap_at = [&](double t) { return sim::IsFree(world, p + t * d + (wall + 0.02) * n); };
    if (!gap_at(0.0)) continue;
    double t0 = 0, t1 = 0, deepest = 0;
    for (; t0 > -6 && gap_at(t0 - 0.01); t0 -= 0.01) {
    }
    for (; t1 < 6 && gap_at(t1 + 0.01); t1 += 0.01) {
    }
    for (double t = t0; t <= t1; t += 0.05) {
      deepest = std::max(deepest, FreeRun(world, p + t * d + wall * n, n, 2.0));
    }
    const double gap = t1 - t0 + 0.01;
    if (deepest > recess_max && gap >= o.junction_min_width_m) junction = true;
    if (gap >= o.door_min_width_m && gap <= o.door_max_width_m) door = true;
  }
  if (junction) return PlaceClass::kJunction;
  if (door) return PlaceClass::kDoorArea;
  const double end = std::min(FreeRun(world, p, d, o.corridor_end_distance_m + 0.1),
                              FreeRun(world, p, -d, o.corridor_end_distance_m + 0.1));
  if (end <= o.corridor_end_distance_m) return PlaceClass::kCorridorEnd;
  return PlaceClass::kCorridorMiddle;
}

std::vector<ExpectedDoor> ExpectedDoors(const sim::World& world,
                                        const std::vector<Eigen::Vector2d>& path,
                                        double max_lateral_m) {
  std::vector<ExpectedDoor> out;
  for (size_t leg = 0; leg + 1 < path.size(); ++leg) {
    const Eigen::Vector2d a = path[leg], b = path[leg + 1];
    const double len = (b - a).norm();
    if (len < 1e-6) continue;
    const Eigen::Vector2d d = (b - a) / len;
    for (size_t i = 0; i < world.doors.size(); ++i) {
      const sim::Door& door = world.doors[i];
      if (std::abs(door.normal.dot(d)) > 1e-6) continue;  // wall not parallel to the leg
      const Eigen::Vector2d v = door.center - a;
      const double along = v.dot(d), lateral = d.x() * v.y() - d.y() * v.x();
      if (along <= 0 || along >= len || std::abs(lateral) > max_lateral_m) continue;
      out.push_back({static_cast<int>(i), leg, lateral > 0 ? Side::kLeft : Side::kRight});
    }
  }
  return out;
}

std::string SharedDataDir() {
#ifdef SIGNMAP_SHARED_DATA_DIR
  const std::string dir = SIGNMAP_SHARED_DATA_DIR;
  if (std::filesystem::is_directory(dir)) return dir;
#endif
  return "";
}

}  // namespace signmap::laser::testing
