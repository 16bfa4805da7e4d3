#include "libs/laser/corridor_tracker.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace signmap::laser {

absl::Status CorridorTrackerOptions::Validate() const {
  if (absl::Status st = features.Validate(); !st.ok()) return st;
  for (auto [name, v] :
       {std::pair<const char*, double>{"max_observation_distance_m", max_observation_distance_m},
        {"max_extent_uncertainty_m", max_extent_uncertainty_m},
        {"association_distance_m", association_distance_m},
        {"finalize_distance_m", finalize_distance_m}}) {
    if (!(std::isfinite(v) && v > 0)) {
      return absl::InvalidArgumentError(
          absl::StrCat("options.", name, ": must be > 0 (got ", v, ")"));
    }
  }
  if (min_observations < 1) {
    return absl::InvalidArgumentError("options.min_observations: must be >= 1");
  }
  return absl::OkStatus();
}

absl::StatusOr<CorridorTracker> CorridorTracker::Create(const CorridorTrackerOptions& options) {
  if (absl::Status st = options.Validate(); !st.ok()) return st;
  return CorridorTracker(options);
}

DoorEvent CorridorTracker::ToEvent(const Track& t) const {
  DoorEvent e;
  e.side = t.side;
  e.center_odom = t.Center();
  e.along_m = t.along_sum / t.n;
  e.begin_along_m = t.begin_sum / t.n;
  e.end_along_m = t.end_sum / t.n;
  e.width_m = e.end_along_m - e.begin_along_m;
  e.open = t.open;
  e.depth_m = t.open ? std::numeric_limits<double>::infinity() : t.depth_sum / t.n;
  e.stamp_s = t.best_stamp;
  e.num_observations = t.n;
  return e;
}

absl::StatusOr<CorridorTrackerUpdate> CorridorTracker::Update(const LaserScan& scan,
                                                              const Pose2D& T_odom_laser) {
  if (!std::isfinite(T_odom_laser.x_m) || !std::isfinite(T_odom_laser.y_m) ||
      !std::isfinite(T_odom_laser.yaw_rad)) {
    return absl::InvalidArgumentError("T_odom_laser: not finite");
  }
  const double prior = has_axis_ ? axis_odom_rad_ - T_odom_laser.yaw_rad : 0.0;
  absl::StatusOr<CorridorFeatures> features =
      ExtractCorridorFeatures(scan, options_.features, prior);
  if (!features.ok()) return features.status();

  if (has_pose_) {
    along_m_ += std::hypot(T_odom_laser.x_m - last_pose_.x_m, T_odom_laser.y_m - last_pose_.y_m);
  }
  last_pose_ = T_odom_laser;
  has_pose_ = true;

  CorridorTrackerUpdate update;
  const CorridorFeatures& f = *features;
  if (f.has_corridor) {
    axis_odom_rad_ = T_odom_laser.yaw_rad + f.axis_rad;
    has_axis_ = true;
    // Corridor frame → laser frame → odom.
    const double c = std::cos(f.axis_rad), s = std::sin(f.axis_rad);
    // A door at x′ ahead of a robot driving forward is passed x′ metres of
    // path later (a robot reversing past doors would need −x′).
    for (const SideOpening& g : f.openings) {
      if (g.kind != OpeningKind::kDoor || !g.complete ||
          g.extent_uncertainty_m > options_.max_extent_uncertainty_m ||
          std::abs(g.Center()) > options_.max_observation_distance_m) {
        continue;
      }
      const double wall = g.side == Side::kLeft ? f.wall_left_m : -f.wall_right_m;
      const Eigen::Vector2d q(g.Center(), wall);
      const Eigen::Vector2d p_laser(c * q.x() - s * q.y(), s * q.x() + c * q.y());
      const Eigen::Vector2d center = T_odom_laser.Apply(p_laser);
      Track* track = nullptr;
      for (Track& t : tracks_) {
        if (t.side == g.side && (t.Center() - center).norm() < options_.association_distance_m) {
          track = &t;
          break;
        }
      }
      if (!track) {
        tracks_.push_back(Track{g.side});
        track = &tracks_.back();
      }
      track->center_sum += center;
      track->along_sum += along_m_ + g.Center();
      track->begin_sum += along_m_ + g.begin_m;
      track->end_sum += along_m_ + g.end_m;
      track->depth_sum += std::isfinite(g.depth_m) ? g.depth_m : 0.0;
      track->open = track->open || g.open;
      track->n += 1;
      track->last_seen_along = along_m_;
      if (std::abs(g.Center()) < track->best_abs_x) {
        track->best_abs_x = std::abs(g.Center());
        track->best_stamp = scan.stamp_s;
      }
    }
  }
  // Beside a door: the robot's position along the corridor lies within the
  // opening. Checked geometrically from the pose for every open track, so a
  // door that is out of view while beside the robot (a 180° laser) counts.
  const double axis = f.has_corridor ? f.axis_rad : 0.0;
  const Eigen::Vector2d axis_odom(std::cos(T_odom_laser.yaw_rad + axis),
                                  std::sin(T_odom_laser.yaw_rad + axis));
  for (Track& t : tracks_) {
    const double x =
        axis_odom.dot(t.Center() - Eigen::Vector2d(T_odom_laser.x_m, T_odom_laser.y_m));
    const double half = 0.5 * (t.end_sum - t.begin_sum) / t.n;
    if (std::abs(x) <= half) t.beside = true;
  }
  // Close the tracks the robot has left behind.
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    const double end_along = it->end_sum / it->n;
    const bool passed = along_m_ > end_along + options_.finalize_distance_m;
    const bool lost = along_m_ > it->last_seen_along + options_.finalize_distance_m;
    if (!passed && !lost) {
      ++it;
      continue;
    }
    if (it->beside && it->n >= options_.min_observations) update.events.push_back(ToEvent(*it));
    it = tracks_.erase(it);
  }
  update.features = std::move(*features);
  update.along_m = along_m_;
  return update;
}

std::vector<DoorEvent> CorridorTracker::Flush() {
  std::vector<DoorEvent> events;
  for (const Track& t : tracks_) {
    if (t.beside && t.n >= options_.min_observations) events.push_back(ToEvent(t));
  }
  tracks_.clear();
  return events;
}

}  // namespace signmap::laser
