#include "libs/vslam/sim_drive.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "libs/sim/builtin_worlds.h"
#include "libs/sim/recorder.h"

namespace signmap::vslam {

absl::StatusOr<std::unique_ptr<SimDrive>> SimDrive::Create(const SimDriveOptions& o) {
  if (!(o.rate_hz > 0) || !(o.control_rate_hz >= o.rate_hz))
    return absl::InvalidArgumentError("sim drive: need rate_hz > 0 and control_rate_hz >= rate_hz");
  std::unique_ptr<SimDrive> d(new SimDrive());
  d->options_ = o;
  absl::StatusOr<sim::World> world = sim::LoadWorld(o.world);
  if (!world.ok()) return world.status();
  d->world_ = *std::move(world);
  if (d->world_.tour.empty())
    return absl::InvalidArgumentError("sim drive: world \"" + o.world + "\" has no tour");
  sim::CameraOptions cam;
  cam.intrinsics = o.intrinsics;
  cam.difficulty = o.difficulty;
  cam.render_depth = o.render_depth;
  cam.seed = o.seed * 7919 + 3;
  absl::StatusOr<std::unique_ptr<sim::CameraRenderer>> r = sim::CameraRenderer::Create(d->world_, cam);
  if (!r.ok()) return r.status();
  d->renderer_ = *std::move(r);
  sim::RobotOptions ro;
  ro.seed = o.seed;
  ro.odometry_noise = ro.odometry_noise.Scaled(o.odometry_noise_scale);
  d->robot_ = std::make_unique<sim::DiffDriveRobot>(d->world_, ro, d->world_.start);
  std::vector<Eigen::Vector2d> path = {{d->world_.start.x_m, d->world_.start.y_m}};
  if (o.laps < 1) return absl::InvalidArgumentError("sim drive: laps must be >= 1");
  for (int lap = 0; lap < o.laps; ++lap)
    path.insert(path.end(), d->world_.tour.begin(), d->world_.tour.end());
  sim::PathFollowerOptions fo;
  fo.cruise_speed_m_s = o.cruise_speed_m_s;
  d->follower_ = std::make_unique<sim::PathFollower>(path, fo);
  return d;
}

double DistanceToNearestSurface(const sim::World& world,
                                const std::vector<sim::WallSegment>& walls,
                                const Eigen::Vector3d& p) {
  double best = std::min(std::abs(p.z()), std::abs(p.z() - world.wall_height_m));
  const Eigen::Vector2d q = p.head<2>();
  for (const sim::WallSegment& w : walls) {
    const Eigen::Vector2d ab = w.b - w.a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((q - w.a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    double d = (q - (w.a + t * ab)).norm();
    // Above the ceiling or below the floor the face is farther away.
    if (p.z() < 0) d = std::hypot(d, p.z());
    if (p.z() > world.wall_height_m) d = std::hypot(d, p.z() - world.wall_height_m);
    best = std::min(best, d);
  }
  return best;
}

Eigen::Isometry3d SimDrive::T_base_camera() const {
  return sim::CameraPoseInMap(Pose2D{}, options_.mount);
}

bool SimDrive::Next(SimFrame* f) {
  if (finished_) return false;
  if (k_ > 0) {
    if (follower_->done()) {
      finished_ = true;
      return false;
    }
    const int steps = std::max(1, static_cast<int>(std::lround(options_.control_rate_hz /
                                                               options_.rate_hz)));
    const double dt = 1.0 / (options_.rate_hz * steps);
    for (int s = 0; s < steps; ++s) {
      const sim::VelocityCommand cmd = follower_->Update(robot_->pose());
      robot_->Step(cmd.linear_m_s, cmd.angular_rad_s, dt);
    }
  }
  f->index = k_;
  f->stamp_s = k_ / options_.rate_hz;
  f->T_map_base = robot_->pose();
  f->odometry = robot_->odometry();
  f->odometry.stamp_s = f->stamp_s;
  f->distance_m = robot_->distance_travelled_m();
  const sim::RenderedView view =
      renderer_->Render(f->T_map_base, options_.mount, static_cast<uint64_t>(k_));
  // Fresh buffers: callers may keep earlier frames (cv::Mat shares data).
  cv::Mat grey;
  cv::cvtColor(view.bgr, grey, cv::COLOR_BGR2GRAY);
  f->grey = grey;
  f->depth_m = view.depth_m;
  f->T_map_camera = view.T_map_camera;
  ++k_;
  return true;
}

}  // namespace signmap::vslam
