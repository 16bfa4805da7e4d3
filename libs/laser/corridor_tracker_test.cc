// Door-area events and place classes over whole simulator tours, scored
// against ground truth derived from the world geometry.
#include "libs/laser/corridor_tracker.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "absl/strings/str_format.h"
#include "libs/laser/laser_slam_2d.h"
#include "libs/laser/laser_test_util.h"
#include "libs/sim/builtin_worlds.h"

namespace signmap::laser {
namespace {

using testing::DriveTour;
using testing::ExpectedDoor;
using testing::SimRun;

struct DoorScore {
  int expected = 0, events = 0, matched = 0, duplicates = 0, wrong_side = 0;
  double max_error_m = 0, sum_error_m = 0;
  double Precision() const { return events ? static_cast<double>(matched) / events : 0; }
  double Recall() const { return expected ? static_cast<double>(matched) / expected : 0; }
};

// Each expected (door, leg, side) may be matched once by an event of that leg
// within max_error_m; extra events on a matched door count as duplicates.
DoorScore ScoreDoors(const sim::World& world, const SimRun& run,
                     const std::vector<DoorEvent>& events, double max_error_m) {
  const std::vector<ExpectedDoor> expected = testing::ExpectedDoors(world, run.path);
  DoorScore s;
  s.expected = static_cast<int>(expected.size());
  s.events = static_cast<int>(events.size());
  std::vector<bool> used(expected.size(), false);
  for (const DoorEvent& e : events) {
    size_t idx = 0;
    while (idx + 1 < run.scans.size() && run.scans[idx].stamp_s < e.stamp_s) ++idx;
    const size_t leg = run.leg[idx];
    int best = -1;
    double best_d = 1e9;
    for (size_t k = 0; k < expected.size(); ++k) {
      if (expected[k].leg != leg) continue;
      const double d = (world.doors[expected[k].door_index].center - e.center_odom).norm();
      if (d < best_d) best_d = d, best = static_cast<int>(k);
    }
    if (best < 0 || best_d > max_error_m) continue;
    if (expected[best].side != e.side) {
      ++s.wrong_side;
      continue;
    }
    if (used[best]) {
      ++s.duplicates;
      continue;
    }
    used[best] = true;
    ++s.matched;
    s.max_error_m = std::max(s.max_error_m, best_d);
    s.sum_error_m += best_d;
  }
  return s;
}

std::vector<DoorEvent> RunTracker(const SimRun& run, const std::vector<Pose2D>& poses,
                                  const CorridorTrackerOptions& options = {}) {
  CorridorTracker tracker = CorridorTracker::Create(options).value();
  std::vector<DoorEvent> events;
  for (size_t i = 0; i < run.scans.size(); ++i) {
    absl::StatusOr<CorridorTrackerUpdate> u = tracker.Update(run.scans[i], poses[i]);
    EXPECT_TRUE(u.ok()) << u.status();
    if (!u.ok()) continue;
    events.insert(events.end(), u->events.begin(), u->events.end());
  }
  const std::vector<DoorEvent> rest = tracker.Flush();
  events.insert(events.end(), rest.begin(), rest.end());
  return events;
}

sim::RobotOptions NoiseFree() {
  sim::RobotOptions o;
  o.odometry_noise = sim::OdometryNoise::None();
  return o;
}

TEST(CorridorTrackerTest, Hotel5TourReportsEveryDoorOncePerPass) {
  const sim::World world = sim::BuiltinWorld("hotel5").value();
  const SimRun run = DriveTour(world, {}, NoiseFree());
  ASSERT_GT(run.scans.size(), 1000u);
  const std::vector<DoorEvent> events = RunTracker(run, run.odom);
  const DoorScore s = ScoreDoors(world, run, events, 0.3);
  std::printf(
      "hotel5 tour (%zu scans, exact odometry): %d expected, %d events, %d matched, "
      "precision %.3f recall %.3f, position error mean %.3f max %.3f m, "
      "duplicates %d, wrong side %d\n",
      run.scans.size(), s.expected, s.events, s.matched, s.Precision(), s.Recall(),
      s.matched ? s.sum_error_m / s.matched : 0.0, s.max_error_m, s.duplicates, s.wrong_side);
  EXPECT_EQ(s.expected, 60);  // 30 doors, passed twice
  EXPECT_EQ(s.matched, s.expected);
  EXPECT_EQ(s.events, s.expected);
  EXPECT_EQ(s.wrong_side, 0);
  EXPECT_LT(s.max_error_m, 0.3);
  for (const DoorEvent& e : events) {
    EXPECT_NEAR(e.width_m, 0.9, 0.15);
    EXPECT_NEAR(e.depth_m, 0.15, 0.03);
  }
}

TEST(CorridorTrackerTest, OfficeTourDoors) {
  const sim::World world = sim::BuiltinWorld("office").value();
  const SimRun run = DriveTour(world, {}, NoiseFree());
  const DoorScore s = ScoreDoors(world, run, RunTracker(run, run.odom), 0.3);
  std::printf(
      "office tour (%zu scans): %d expected, %d events, %d matched, precision %.3f "
      "recall %.3f, max error %.3f m\n",
      run.scans.size(), s.expected, s.events, s.matched, s.Precision(), s.Recall(), s.max_error_m);
  EXPECT_GE(s.Recall(), 0.95);
  EXPECT_GE(s.Precision(), 0.95);
}

// The front half of a 360° scan: a SICK-like 180° laser (beams -90°..+90°).
LaserScan FrontHalf(const LaserScan& full) {
  LaserScan s = full;
  s.ranges_m.clear();
  s.intensities.clear();
  const size_t n = full.ranges_m.size();
  size_t first = n;
  for (size_t i = 0; i < n; ++i) {
    const double a = full.BeamAngle(i);
    if (a < -M_PI / 2 - 1e-9 || a > M_PI / 2 + 1e-9) continue;
    if (first == n) first = i;
    s.ranges_m.push_back(full.ranges_m[i]);
  }
  s.angle_min_rad = full.BeamAngle(first);
  s.angle_max_rad = s.angle_min_rad + (s.ranges_m.size() - 1) * s.angle_increment_rad;
  return s;
}

TEST(CorridorTrackerTest, Hotel5DoorsWith180DegreeLaser) {
  const sim::World world = sim::BuiltinWorld("hotel5").value();
  SimRun run = DriveTour(world, {}, NoiseFree());
  for (LaserScan& s : run.scans) s = FrontHalf(s);
  const DoorScore s = ScoreDoors(world, run, RunTracker(run, run.odom), 0.3);
  std::printf(
      "hotel5 tour, 180-degree laser: %d expected, %d events, %d matched, precision %.3f "
      "recall %.3f, max error %.3f m\n",
      s.expected, s.events, s.matched, s.Precision(), s.Recall(), s.max_error_m);
  EXPECT_GE(s.Recall(), 0.95);
  EXPECT_GE(s.Precision(), 0.95);
}

TEST(CorridorTrackerTest, Hotel5DoorsFromNoisyOdometryThroughLaserSlam) {
  const sim::World world = sim::BuiltinWorld("hotel5").value();
  sim::RobotOptions ro;  // default odometry noise: ~3 m RMSE over the tour
  ro.seed = 7;
  const SimRun run = DriveTour(world, {}, ro);
  auto slam = LaserSlam2D::Create().value();
  std::vector<Pose2D> corrected;
  for (size_t i = 0; i < run.scans.size(); ++i) {
    corrected.push_back(slam->AddScan(run.scans[i], run.odom[i]).value().T_map_base);
  }
  const DoorScore with_slam = ScoreDoors(world, run, RunTracker(run, corrected), 0.3);
  const DoorScore with_odom = ScoreDoors(world, run, RunTracker(run, run.odom), 0.3);
  std::printf(
      "hotel5 tour, noisy odometry: doors within 0.3 m with LaserSlam2D poses: precision "
      "%.3f recall %.3f (max error %.3f m); with raw odometry: precision %.3f recall %.3f\n",
      with_slam.Precision(), with_slam.Recall(), with_slam.max_error_m, with_odom.Precision(),
      with_odom.Recall());
  EXPECT_GE(with_slam.Recall(), 0.95);
  EXPECT_GE(with_slam.Precision(), 0.95);
  EXPECT_LT(with_slam.max_error_m, 0.3);
}

// Place class over a tour against TruePlaceClass; prints the confusion matrix.
double PlaceAccuracy(const std::string& name, double* paper_accuracy) {
  const sim::World world = sim::BuiltinWorld(name).value();
  const SimRun run = DriveTour(world, {}, NoiseFree());
  CorridorTracker tracker = CorridorTracker::Create().value();
  const CorridorFeatureOptions options;
  std::array<std::array<int, kNumPlaceClasses>, kNumPlaceClasses> confusion{};
  int correct = 0, paper_total = 0, paper_correct = 0;
  for (size_t i = 0; i < run.scans.size(); ++i) {
    const CorridorTrackerUpdate u = tracker.Update(run.scans[i], run.odom[i]).value();
    const PlaceClass truth = testing::TruePlaceClass(world, run.truth[i], options);
    confusion[static_cast<int>(truth)][static_cast<int>(u.features.place)]++;
    if (truth == u.features.place) {
      ++correct;
    } else if (std::getenv("SIGNMAP_LASER_VERBOSE")) {
      std::printf("  mismatch at (%.2f, %.2f, %.0f deg): truth %s, %s\n", run.truth[i].x_m,
                  run.truth[i].y_m, run.truth[i].yaw_rad * 180 / M_PI, PlaceClassName(truth),
                  DescribeFeatures(u.features).c_str());
    }
    // The paper's rule only knows middle vs end (within D_max of an end).
    if (u.features.paper_place != PlaceClass::kUnknown && name == "hotel5") {
      ++paper_total;
      const double x = run.truth[i].x_m;
      const bool end_in_range = x < 12.0 || x > 45.0 - 12.0;
      paper_correct += (u.features.paper_place == PlaceClass::kCorridorEnd) == end_in_range;
    }
  }
  const double acc = static_cast<double>(correct) / run.scans.size();
  std::printf("%s tour: %zu scans, place-class accuracy %.3f\n  truth \\ detected:", name.c_str(),
              run.scans.size(), acc);
  for (int c = 1; c < kNumPlaceClasses; ++c) std::printf(" %16s", PlaceClassName(PlaceClass(c)));
  std::printf("\n");
  for (int t = 1; t < kNumPlaceClasses; ++t) {
    int row = 0;
    for (int c = 0; c < kNumPlaceClasses; ++c) row += confusion[t][c];
    if (!row) continue;
    std::printf("  %16s", PlaceClassName(PlaceClass(t)));
    for (int c = 1; c < kNumPlaceClasses; ++c) std::printf(" %16d", confusion[t][c]);
    std::printf("   (unknown %d)\n", confusion[t][0]);
  }
  if (paper_total) {
    *paper_accuracy = static_cast<double>(paper_correct) / paper_total;
    std::printf("  paper rule (middle vs end within D_max): %d decided, accuracy %.3f\n",
                paper_total, *paper_accuracy);
  }
  return acc;
}

TEST(CorridorTrackerTest, PlaceClassAccuracyOverTours) {
  double paper = -1;
  EXPECT_GE(PlaceAccuracy("hotel5", &paper), 0.95);
  EXPECT_GE(paper, 0.95);
  EXPECT_GE(PlaceAccuracy("office", &paper), 0.90);
  EXPECT_GE(PlaceAccuracy("loop", &paper), 0.90);
}

TEST(CorridorTrackerTest, RejectsBadInputWithoutChangingState) {
  CorridorTracker tracker = CorridorTracker::Create().value();
  LaserScan empty;
  absl::StatusOr<CorridorTrackerUpdate> u = tracker.Update(empty, {});
  EXPECT_EQ(u.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(u.status().message(), ::testing::HasSubstr("scan.ranges_m"));
  u = tracker.Update(empty, {std::nan(""), 0, 0});
  EXPECT_THAT(u.status().message(), ::testing::HasSubstr("T_odom_laser"));
  EXPECT_EQ(tracker.along_m(), 0.0);
  CorridorTrackerOptions bad;
  bad.min_observations = 0;
  EXPECT_THAT(CorridorTracker::Create(bad).status().message(),
              ::testing::HasSubstr("options.min_observations"));
}

}  // namespace
}  // namespace signmap::laser
