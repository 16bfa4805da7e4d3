// laser_bench: time per scan of the corridor features, the grid update and
// the scan matching (LaserSlam2D: match + insertion + field rebuild), on the
// simulator's hotel5 tour (400-beam 360° scans, 12 m). One thread.
//
//   build-laser/bin/laser_bench [world]   (default hotel5)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "libs/laser/corridor_features.h"
#include "libs/laser/laser_slam_2d.h"
#include "libs/laser/occupancy_grid_mapper.h"
#include "libs/laser/scan_matcher.h"
#include "libs/laser/scan_points.h"
#include "libs/sim/builtin_worlds.h"
#include "libs/sim/laser.h"
#include "libs/sim/robot.h"

namespace {

using Clock = std::chrono::steady_clock;
using namespace signmap;

void Report(const char* what, std::vector<double> ms) {
  std::sort(ms.begin(), ms.end());
  double sum = 0;
  for (double v : ms) sum += v;
  std::printf("%-34s n=%5zu  mean %7.3f ms  median %7.3f  p95 %7.3f  max %7.3f\n", what, ms.size(),
              sum / ms.size(), ms[ms.size() / 2], ms[ms.size() * 95 / 100], ms.back());
}

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

}  // namespace

int main(int argc, char** argv) {
  const std::string name = argc > 1 ? argv[1] : "hotel5";
  absl::StatusOr<sim::World> world = sim::BuiltinWorld(name);
  if (!world.ok()) {
    std::fprintf(stderr, "%s\n", std::string(world.status().message()).c_str());
    return 1;
  }
  const sim::LaserSimulator laser = sim::LaserSimulator::Create(*world, {}).value();
  sim::DiffDriveRobot robot(*world, {}, world->start);
  std::vector<Eigen::Vector2d> path{{world->start.x_m, world->start.y_m}};
  path.insert(path.end(), world->tour.begin(), world->tour.end());
  sim::PathFollower follower(path);
  std::vector<LaserScan> scans;
  std::vector<Pose2D> truth, odom;
  for (int step = 0; !follower.done() && step < 200000; ++step) {
    if (step % 5 == 0) {
      scans.push_back(laser.Scan(robot.pose(), robot.time_s(), scans.size()));
      truth.push_back(robot.pose());
      odom.push_back(robot.odometry().pose_odom_base);
    }
    const sim::VelocityCommand c = follower.Update(robot.pose());
    robot.Step(c.linear_m_s, c.angular_rad_s, 0.02);
  }
  std::printf("%s tour: %zu scans of %zu beams\n", name.c_str(), scans.size(),
              scans[0].ranges_m.size());

  std::vector<double> t_feat, t_grid, t_match, t_slam;
  laser::OccupancyGridMapper mapper = laser::OccupancyGridMapper::Create().value();
  for (size_t i = 0; i < scans.size(); ++i) {
    auto t0 = Clock::now();
    absl::StatusOr<laser::CorridorFeatures> f = laser::ExtractCorridorFeatures(scans[i]);
    auto t1 = Clock::now();
    if (!mapper.InsertScan(scans[i], truth[i]).ok()) return 1;
    auto t2 = Clock::now();
    if (!f.ok()) return 1;
    t_feat.push_back(Ms(t0, t1));
    t_grid.push_back(Ms(t1, t2));
  }
  // Matching alone, against the finished map, from a perturbed prior.
  const laser::CorrelativeScanMatcher matcher = laser::CorrelativeScanMatcher::Create().value();
  for (size_t i = 0; i < scans.size(); i += 5) {
    const Eigen::Vector2d c(truth[i].x_m, truth[i].y_m), r(14, 14);
    const laser::LikelihoodField field =
        laser::LikelihoodField::FromMapper(mapper, c - r, c + r, 0.08);
    const std::vector<Eigen::Vector2d> pts = laser::ScanToPoints(scans[i], 12.0);
    const Pose2D prior{truth[i].x_m + 0.1, truth[i].y_m - 0.05, truth[i].yaw_rad + 0.03};
    auto t0 = Clock::now();
    if (!matcher.Match(field, pts, prior).ok()) return 1;
    t_match.push_back(Ms(t0, Clock::now()));
  }
  auto slam = laser::LaserSlam2D::Create().value();
  for (size_t i = 0; i < scans.size(); ++i) {
    auto t0 = Clock::now();
    if (!slam->AddScan(scans[i], odom[i]).ok()) return 1;
    t_slam.push_back(Ms(t0, Clock::now()));
  }
  Report("corridor features", t_feat);
  Report("grid update (400 rays, 5 cm)", t_grid);
  Report("correlative match (+GN)", t_match);
  Report("LaserSlam2D::AddScan (all)", t_slam);
  return 0;
}
