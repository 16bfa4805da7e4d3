// Steps 3 and 4 of the mission: localize on the stored map, plan on the
// stored grid, drive there. The robot is a new simulated robot (own noise
// seeds) placed at options.localization_start; its LOCALIZATION session gets
// the true start plus a fixed error as the initial guess. Between scans the
// robot's pose estimate is the session's latest map → odom correction
// applied to the current odometry (REP-105), which is what the path
// follower steers by; the truth is only used for the printed errors.
#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "clients/demo_robot/conversions.h"
#include "clients/demo_robot/mission_internal.h"
#include "libs/common/status_macros.h"
#include "libs/planning/grid_planner.h"

namespace signmap::demo_robot {
namespace {

double Dist(const Pose2D& a, const Pose2D& b) { return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m); }
double YawDiff(const Pose2D& a, const Pose2D& b) {
  return std::abs(Pose2D::NormalizeAngle(a.yaw_rad - b.yaw_rad));
}
Eigen::Vector2d Xy(const Pose2D& p) { return {p.x_m, p.y_m}; }

}  // namespace

absl::StatusOr<NavigationSummary> RunNavigation(const MissionOptions& opt, const sim::World& world,
                                                Services* svc, const QueryResult& goal) {
  NavigationSummary out;
  out.start_truth = opt.localization_start;
  out.initial_guess = {
      opt.localization_start.x_m + opt.initial_guess_error.x_m,
      opt.localization_start.y_m + opt.initial_guess_error.y_m,
      Pose2D::NormalizeAngle(opt.localization_start.yaw_rad + opt.initial_guess_error.yaw_rad)};
  out.guess_error_m = Dist(out.initial_guess, out.start_truth);
  out.guess_error_rad = YawDiff(out.initial_guess, out.start_truth);

  ASSIGN_OR_RETURN(sim::LaserSimulator laser, MakeLaser(world, opt, 11));
  sim::DiffDriveRobot robot = MakeRobot(world, opt, 12, opt.localization_start);
  const Pose2D T_base_laser = laser.options().mount;
  const std::string session_id = opt.map_id + "-localization";
  ASSIGN_OR_RETURN(
      std::unique_ptr<ScopedSession> session,
      StartSession(opt, svc, session_id, v1::SESSION_MODE_LOCALIZATION,
                   LaserDescriptionOf(laser.Scan(opt.localization_start, 0, 0), T_base_laser),
                   &out.initial_guess));
  ASSIGN_OR_RETURN(
      std::unique_ptr<SlamTrackStream> track,
      SlamTrackStream::Open(svc->slam.get(), session_id, absl::Seconds(opt.max_drive_s * 4 + 600)));

  const double dt = 1.0 / opt.control_rate_hz;
  const int scan_every =
      std::max(1, static_cast<int>(std::lround(opt.control_rate_hz / opt.scan_rate_hz)));
  Pose2D T_map_odom = out.initial_guess * robot.odometry().pose_odom_base.Inverse();
  Pose2D last_estimate = out.initial_guess;
  uint64_t scan_index = 0;
  double stamp = 0;
  // One scan at the current simulator time; returns the estimate.
  auto scan_now = [&]() -> absl::StatusOr<Pose2D> {
    const LaserScan scan = laser.Scan(robot.pose(), stamp, scan_index++);
    ASSIGN_OR_RETURN(v1::ScanResult r,
                     track->Scan(ToProto(robot.odometry(), stamp), ToProto(scan, stamp)));
    T_map_odom = FromProto(r.map_to_odom());
    last_estimate = FromProto(r.pose());
    ++out.scans;
    if (r.matched()) ++out.scans_matched;
    return last_estimate;
  };

  // 3. Localize: stand still for a few scans.
  for (int k = 0; k < opt.settle_scans; ++k) {
    ASSIGN_OR_RETURN(Pose2D est, scan_now());
    (void)est;
    stamp += 1.0 / opt.scan_rate_hz;
    robot.Step(0, 0, 1.0 / opt.scan_rate_hz);
  }
  out.settled_error_m = Dist(last_estimate, robot.pose());
  out.settled_error_rad = YawDiff(last_estimate, robot.pose());
  if (opt.log) {
    *opt.log << absl::StrFormat("  localized after %d scans: error %.3f m, %.2f deg\n",
                                opt.settle_scans, out.settled_error_m,
                                out.settled_error_rad * 180 / M_PI);
  }

  // 4. Plan on the stored grid from the localized pose to the goal.
  out.goal_m = goal.door_m + opt.goal_standoff_m * goal.normal;
  out.true_goal_m = goal.true_door_m + opt.goal_standoff_m * goal.true_door_normal;
  ASSIGN_OR_RETURN(v1::OccupancyGrid grid_proto, svc->map->GetLatestGrid(opt.map_id));
  ASSIGN_OR_RETURN(datasets::OccupancyGrid grid, FromProto(grid_proto));
  ASSIGN_OR_RETURN(planning::Costmap costmap, planning::Costmap::Build(grid));
  absl::StatusOr<planning::PlannedPath> plan =
      planning::PlanPath(costmap, Xy(last_estimate), out.goal_m);
  if (!plan.ok()) {
    out.plan_error = plan.status().ToString();
    out.final_truth = robot.pose();
    out.final_error_m = out.settled_error_m;
    ASSIGN_OR_RETURN(v1::StreamEnd end, track->Finish());
    (void)end;
    return out;
  }
  out.planned = true;
  out.path_length_m = plan->length_m;
  out.path_waypoints = static_cast<int>(plan->waypoints_m.size());
  out.expanded_cells = plan->expanded_cells;
  if (opt.log) {
    *opt.log << absl::StrFormat("  planned %.2f m in %d waypoints (%ld cells expanded)\n",
                                plan->length_m, out.path_waypoints, plan->expanded_cells);
  }

  sim::PathFollower follower(plan->waypoints_m);
  const double drive_start = stamp;
  const double start_distance = robot.distance_travelled_m();
  double sq_sum = 0;
  int tracked = 0;
  for (int64_t step = 0;; ++step) {
    if (step % scan_every == 0) {
      ASSIGN_OR_RETURN(Pose2D est, scan_now());
      const double e = Dist(est, robot.pose());
      sq_sum += e * e;
      ++tracked;
      out.track_max_error_m = std::max(out.track_max_error_m, e);
      if (follower.done()) {
        out.reached = true;
        break;
      }
      if (stamp - drive_start > opt.max_drive_s) break;
    }
    const Pose2D estimate = T_map_odom * robot.odometry().pose_odom_base;
    const sim::VelocityCommand cmd = follower.Update(estimate);
    robot.Step(cmd.linear_m_s, cmd.angular_rad_s, dt);
    stamp += dt;
  }
  out.drive_s = stamp - drive_start;
  out.driven_m = robot.distance_travelled_m() - start_distance;
  out.track_rmse_m = tracked > 0 ? std::sqrt(sq_sum / tracked) : 0;
  out.final_truth = robot.pose();
  out.final_error_m = Dist(last_estimate, robot.pose());
  out.final_to_goal_m = (Xy(out.final_truth) - out.goal_m).norm();
  out.final_to_true_goal_m = (Xy(out.final_truth) - out.true_goal_m).norm();
  out.final_to_true_door_m = (Xy(out.final_truth) - goal.true_door_m).norm();
  ASSIGN_OR_RETURN(v1::StreamEnd end, track->Finish());
  (void)end;
  return out;
}

}  // namespace signmap::demo_robot
