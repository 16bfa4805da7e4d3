// Relocalization and localization-only mode on the simulator's truth
// (hotel5, easy). A first drive (seed 1) maps the first 16 m; a second drive
// (seed 2: other odometry and image noise) of the same corridor provides the
// "kidnapped" and the localization frames, so no query image is one the map
// was built from.
//
// Frames: the tracker's `map` is the odometry frame at the first
// initialization, which is the simulator's `map` at the start (libs/sim
// robot.h), so poses are compared with the truth without alignment.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "libs/vslam/keyframe_bow.h"
#include "libs/vslam/map_io.h"
#include "libs/vslam/sim_drive.h"
#include "libs/vslam/tracker.h"

namespace signmap::vslam {
namespace {

// 16 m of mapping keep each test process (CTest runs one per test) near 20 s
// of CPU; the kidnap jumps back ~10.5 m.
constexpr double kMappedM = 16.0;

double RotationDeg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * 180.0 / M_PI; }

struct PoseError {
  double t_m = 0.0, r_deg = 0.0;
};
PoseError Error(const Eigen::Isometry3d& est, const Eigen::Isometry3d& truth) {
  return {(est.translation() - truth.translation()).norm(),
          RotationDeg(est.linear().transpose() * truth.linear())};
}

struct StoredFrame {
  cv::Mat grey;
  Pose2D odometry;
  Eigen::Isometry3d T_map_camera;  // truth
  double distance_m = 0.0;
};

// Built once per process: the vocabulary, the mapping run; the second
// drive's frames on first use.
struct Shared {
  std::shared_ptr<const bow::Vocabulary> vocabulary;
  VisualOdometryOptions options;
  std::unique_ptr<VisualOdometry> mapper;  // after kMappedM (test (a) goes on with it)
  MapData snapshot;                        // mapper's map right after kMappedM
  Pose2D last_odometry;
  double last_stamp_s = 0.0;
  std::vector<StoredFrame> second;  // seed-2 drive, first 13 m (SecondDrive())
  int mapping_ok = 0, mapping_frames = 0;
};

Shared* shared = nullptr;
std::string skip_reason;

const Shared* GetShared() {
  if (shared != nullptr || !skip_reason.empty()) return shared;
  // The test's compile definition (signmap_cc_test); the environment
  // variable of the same name wins when set.
  const char* env = std::getenv("SIGNMAP_SOURCE_DIR");
  absl::StatusOr<std::string> path = SimVocabularyPath(
      env != nullptr && *env != '\0' ? std::string(env) : std::string(SIGNMAP_SOURCE_DIR));
  if (!path.ok()) {
    skip_reason = std::string(path.status().message());
    return nullptr;
  }
  auto s = std::make_unique<Shared>();
  absl::StatusOr<std::shared_ptr<const bow::Vocabulary>> voc = LoadVocabularyFile(*path);
  EXPECT_TRUE(voc.ok()) << voc.status();  // committed in the repository
  if (!voc.ok()) return nullptr;
  s->vocabulary = *voc;

  SimDriveOptions d;
  d.world = "hotel5";
  d.seed = 1;
  auto drive = SimDrive::Create(d);
  EXPECT_TRUE(drive.ok()) << drive.status();
  if (!drive.ok()) return nullptr;
  s->options.intrinsics = (*drive)->intrinsics();
  s->options.T_base_camera = (*drive)->T_base_camera();
  s->options.vocabulary = s->vocabulary;
  auto vo = VisualOdometry::Create(s->options);
  EXPECT_TRUE(vo.ok()) << vo.status();
  if (!vo.ok()) return nullptr;
  s->mapper = *std::move(vo);
  SimFrame f;
  while ((*drive)->Next(&f) && f.distance_m < kMappedM) {
    absl::StatusOr<TrackResult> r = s->mapper->Track(f.stamp_s, f.grey, f.odometry.pose_odom_base);
    EXPECT_TRUE(r.ok()) << r.status();
    if (!r.ok()) return nullptr;
    ++s->mapping_frames;
    if (r->state == TrackingState::kOk) ++s->mapping_ok;
    s->last_odometry = f.odometry.pose_odom_base;
    s->last_stamp_s = f.stamp_s;
  }
  s->snapshot = ExportMapData(s->mapper->map());
  std::printf("mapped %.0f m: %d/%d frames OK, %zu keyframes, %zu points, %zu in the database\n",
              kMappedM, s->mapping_ok, s->mapping_frames, s->mapper->map().num_keyframes(),
              s->mapper->map().num_points(), s->mapper->keyframe_database()->size());
  shared = s.release();
  return shared;
}

// The second drive's frames (rendered on first use).
const std::vector<StoredFrame>& SecondDrive() {
  if (shared->second.empty()) {
    SimDriveOptions d;
    d.world = "hotel5";
    d.seed = 2;
    auto drive = SimDrive::Create(d);
    EXPECT_TRUE(drive.ok()) << drive.status();
    SimFrame f;
    while (drive.ok() && (*drive)->Next(&f) && f.distance_m < 13.0)
      shared->second.push_back({f.grey, f.odometry.pose_odom_base, f.T_map_camera, f.distance_m});
  }
  return shared->second;
}

#define GET_SHARED_OR_SKIP(var)                                            \
  const Shared* var = GetShared();                                         \
  if (var == nullptr && !skip_reason.empty()) GTEST_SKIP() << skip_reason; \
  ASSERT_NE(var, nullptr)

// Mapping with a vocabulary: every keyframe has its BoW vector and is in the
// tracker's database.
void ExpectKeyframesIndexed(const Shared* s) {
  EXPECT_GE(s->mapping_ok, s->mapping_frames - 20);
  const Map& map = s->mapper->map();
  ASSERT_NE(s->mapper->keyframe_database(), nullptr);
  EXPECT_EQ(s->mapper->keyframe_database()->size(), map.num_keyframes());
  for (const auto& [id, kf] : map.keyframes()) {
    EXPECT_FALSE(kf.bow.empty()) << "keyframe " << id;
    EXPECT_FALSE(kf.bow_features.empty()) << "keyframe " << id;
    absl::StatusOr<bow::BowVector> stored =
        s->mapper->keyframe_database()->Get(static_cast<bow::KeyframeId>(id));
    EXPECT_TRUE(stored.ok()) << "keyframe " << id << ": " << stored.status();
  }
}

// (a) Kidnaps: the robot is carried to another, already mapped place of the
// corridor while its odometry goes on as if nothing happened. The second
// drive's frames in [from_m, to_m) are fed with odometry that continues from
// *last_odometry (increments of the second drive, offset hiding the jump).
// Returns false when it never relocalized.
struct KidnapStats {
  int relocalized_at = -1, ok_after = 0, frames_after = 0, wrong_ok = 0;
  double max_t_after = 0.0, max_r_after = 0.0;
};
KidnapStats Kidnap(VisualOdometry& vo, double from_m, double to_m, Pose2D* last_odometry,
                   double* stamp) {
  KidnapStats st;
  std::vector<const StoredFrame*> frames;
  for (const StoredFrame& f : SecondDrive())
    if (f.distance_m >= from_m && f.distance_m < to_m) frames.push_back(&f);
  EXPECT_GT(frames.size(), 20u);
  if (frames.empty()) return st;
  const Pose2D offset = *last_odometry * frames[0]->odometry.Inverse();
  for (size_t k = 0; k < frames.size(); ++k) {
    *stamp += 0.1;
    *last_odometry = offset * frames[k]->odometry;
    absl::StatusOr<TrackResult> r = vo.Track(*stamp, frames[k]->grey, *last_odometry);
    EXPECT_TRUE(r.ok()) << r.status();
    if (!r.ok()) return st;
    const PoseError e = Error(r->T_map_camera, frames[k]->T_map_camera);
    if (st.relocalized_at < 0 && r->relocalized_keyframe_id >= 0) {
      st.relocalized_at = static_cast<int>(k);
      EXPECT_TRUE(r->relocalization_attempted);
      EXPECT_EQ(r->state, TrackingState::kOk);
      const KeyFrame* kf = vo.map().keyframe(r->relocalized_keyframe_id);
      EXPECT_NE(kf, nullptr);
      if (kf == nullptr) return st;
      const double kf_dist = (kf->CameraCentre() - frames[k]->T_map_camera.translation()).norm();
      std::printf(
          "kidnap to %.1f m: relocalized at kidnapped frame %zu against keyframe %lld "
          "(%.2f m from the true camera), %d inliers, pose error %.3f m / %.2f deg\n",
          from_m, k, static_cast<long long>(r->relocalized_keyframe_id), kf_dist, r->num_tracked,
          e.t_m, e.r_deg);
      EXPECT_LT(kf_dist, 1.5);
      EXPECT_LT(e.t_m, 0.10);
      EXPECT_LT(e.r_deg, 2.0);
    } else if (st.relocalized_at < 0) {
      // Before relocalization nothing may claim OK with the wrong pose.
      if (r->state == TrackingState::kOk && e.t_m > 0.3) {
        if (++st.wrong_ok <= 3)
          std::printf("kidnapped frame %zu: OK with a wrong pose: %d tracked, error %.2f m\n", k,
                      r->num_tracked, e.t_m);
      } else if (r->state != TrackingState::kOk) {
        std::printf("kidnapped frame %zu: %s: %s\n", k, TrackingStateName(r->state),
                    r->reason.substr(0, 160).c_str());
      }
    } else {
      ++st.frames_after;
      if (r->state == TrackingState::kOk) {
        ++st.ok_after;
        st.max_t_after = std::max(st.max_t_after, e.t_m);
        st.max_r_after = std::max(st.max_r_after, e.r_deg);
      }
    }
  }
  std::printf("after relocalization: %d/%d frames OK, max error %.3f m / %.2f deg\n", st.ok_after,
              st.frames_after, st.max_t_after, st.max_r_after);
  return st;
}

void ExpectRelocalized(const KidnapStats& st) {
  EXPECT_EQ(st.wrong_ok, 0);
  EXPECT_GE(st.relocalized_at, 0) << "never relocalized";
  EXPECT_LE(st.relocalized_at, 3);
  EXPECT_GE(st.ok_after, st.frames_after - 2);
  EXPECT_LT(st.max_t_after, 0.15);
  EXPECT_LT(st.max_r_after, 3.0);
}

// hotel5 looks the same every 3 m (identical doors and wall-texture period;
// only the plates differ). First kidnap: from the end of the map (16 m) back
// to 5.5 m, half a period from any alias, so tracking with the odometry prior
// fails and the frame is relocalized. Second: from 9 m forward to 11.5 m,
// 0.5 m from an alias, which the PnP gate lets tracking "follow" with few
// inliers; the inlier drop triggers the relocalization check
// (relocalization_check_ratio) that puts the robot at the true place.
TEST(RelocalizationTest, KidnappedRobotRelocalizesAndKeepsTracking) {
  GET_SHARED_OR_SKIP(s);
  ExpectKeyframesIndexed(s);
  VisualOdometry& vo = *s->mapper;
  const int resets_before = vo.num_resets();
  Pose2D odometry = s->last_odometry;
  double stamp = s->last_stamp_s;
  ExpectRelocalized(Kidnap(vo, 5.5, 9.0, &odometry, &stamp));
  ExpectRelocalized(Kidnap(vo, 11.5, 13.0, &odometry, &stamp));
  EXPECT_EQ(vo.num_resets(), resets_before);
}

// (b) Localization-only mode on the stored map: a second drive starting at an
// unknown pose (3 m into the corridor, odometry in its own frame) relocalizes
// on its first frames, tracks with small error, and the map is unchanged.
TEST(RelocalizationTest, LocalizationModeTracksStoredMapWithoutChangingIt) {
  GET_SHARED_OR_SKIP(s);
  VisualOdometryOptions o = s->options;
  o.localization_only = true;
  absl::StatusOr<PinholeCamera> camera = PinholeCamera::Create(o.intrinsics);
  ASSERT_TRUE(camera.ok());
  absl::StatusOr<std::unique_ptr<Map>> stored = BuildMap(*camera, s->snapshot);
  ASSERT_TRUE(stored.ok()) << stored.status();
  auto vo = VisualOdometry::Create(o, **stored);
  ASSERT_TRUE(vo.ok()) << vo.status();
  const MapData before = ExportMapData((*vo)->map());
  ASSERT_EQ(before.keyframes.size(), s->snapshot.keyframes.size());

  const Pose2D odom_frame{3.0, -2.0, 1.0};  // where this session's odom frame is: unknown to it
  int first_ok = -1, ok = 0, frames = 0;
  std::vector<double> t_err;
  double max_r = 0.0;
  for (const StoredFrame& f : SecondDrive()) {
    if (f.distance_m < 3.0) continue;
    absl::StatusOr<TrackResult> r =
        (*vo)->Track(0.1 * (frames + 1), f.grey, odom_frame * f.odometry);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_FALSE(r->keyframe_inserted);
    EXPECT_FALSE(r->initialized_now);
    if (r->state == TrackingState::kOk) {
      if (first_ok < 0) {
        first_ok = frames;
        EXPECT_GE(r->relocalized_keyframe_id, 0);
      }
      ++ok;
      const PoseError e = Error(r->T_map_camera, f.T_map_camera);
      t_err.push_back(e.t_m);
      max_r = std::max(max_r, e.r_deg);
    } else if (first_ok < 0) {
      EXPECT_EQ(r->state, TrackingState::kLost);
      EXPECT_NE(r->reason.find("relocalization failed"), std::string::npos) << r->reason;
    }
    ++frames;
  }
  ASSERT_GE(first_ok, 0) << "never relocalized";
  std::sort(t_err.begin(), t_err.end());
  std::printf(
      "localization: first OK at frame %d, %d/%d OK, error median %.3f m max %.3f m, max "
      "%.2f deg\n",
      first_ok, ok, frames, t_err[t_err.size() / 2], t_err.back(), max_r);
  EXPECT_LE(first_ok, 2);
  EXPECT_GE(ok, frames - first_ok - 5);
  EXPECT_LT(t_err[t_err.size() / 2], 0.10);
  EXPECT_LT(t_err.back(), 0.25);
  EXPECT_LT(max_r, 3.0);
  // The map is unchanged: same keyframes, points, positions, links and counters.
  const Map& after = (*vo)->map();
  ASSERT_EQ(after.num_keyframes(), before.keyframes.size());
  ASSERT_EQ(after.num_points(), before.points.size());
  for (const StoredMapPoint& p : before.points) {
    const MapPoint* q = after.point(p.id);
    ASSERT_NE(q, nullptr) << p.id;
    EXPECT_EQ(q->p_w, p.p_w) << p.id;
  }
  for (const StoredKeyFrame& k : before.keyframes) {
    const KeyFrame* q = after.keyframe(k.id);
    ASSERT_NE(q, nullptr) << k.id;
    EXPECT_TRUE(q->T_cw.isApprox(k.T_cw, 0.0)) << k.id;
    EXPECT_EQ(q->map_points, k.map_points) << k.id;
  }
  for (const auto& [id, p] : (**stored).points()) {
    EXPECT_EQ(after.point(id)->visible, p.visible);
    EXPECT_EQ(after.point(id)->found, p.found);
  }
}

// (c) Frames without texture, or of another building, stay LOST with a
// reason; nothing crashes and the map is untouched.
TEST(RelocalizationTest, TexturelessAndForeignFramesStayLost) {
  GET_SHARED_OR_SKIP(s);
  VisualOdometryOptions o = s->options;
  o.localization_only = true;
  auto vo = VisualOdometry::Create(o, s->mapper->map());
  ASSERT_TRUE(vo.ok()) << vo.status();
  const size_t points = (*vo)->map().num_points();
  absl::StatusOr<TrackResult> black =
      (*vo)->Track(1.0, cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)), Pose2D{});
  ASSERT_TRUE(black.ok()) << black.status();
  EXPECT_EQ(black->state, TrackingState::kLost);
  EXPECT_NE(black->reason.find("textureless"), std::string::npos) << black->reason;
  EXPECT_EQ(black->relocalized_keyframe_id, -1);
  // A few features (a handful of dots): not enough for a BoW query.
  cv::Mat dots(480, 640, CV_8UC1, cv::Scalar(0));
  for (int k = 0; k < 5; ++k) cv::circle(dots, {100 + 100 * k, 240}, 6, cv::Scalar(255), -1);
  absl::StatusOr<TrackResult> few = (*vo)->Track(2.0, dots, Pose2D{});
  ASSERT_TRUE(few.ok()) << few.status();
  EXPECT_EQ(few->state, TrackingState::kLost);
  EXPECT_FALSE(few->reason.empty());
  // The office world: plenty of features, no place of this map.
  SimDriveOptions d;
  d.world = "office";
  auto office = SimDrive::Create(d);
  ASSERT_TRUE(office.ok()) << office.status();
  SimFrame f;
  int wrong = 0;
  for (int k = 0; k < 20 && (*office)->Next(&f); ++k) {
    if (k % 4 != 0) continue;
    absl::StatusOr<TrackResult> r = (*vo)->Track(3.0 + k, f.grey, f.odometry.pose_odom_base);
    ASSERT_TRUE(r.ok()) << r.status();
    if (r->state == TrackingState::kOk)
      ++wrong;
    else
      EXPECT_NE(r->reason.find("relocalization failed"), std::string::npos) << r->reason;
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ((*vo)->map().num_points(), points);
}

TEST(RelocalizationTest, BadMapsAndOptionsAreInvalidArgument) {
  absl::StatusOr<PinholeCamera> camera = PinholeCamera::Create(CameraIntrinsics{});
  ASSERT_TRUE(camera.ok());
  MapData data;
  StoredKeyFrame kf;
  kf.id = 0;
  kf.keypoints = {cv::KeyPoint(10.f, 10.f, 31.f, -1, 0, 0)};
  kf.descriptors = cv::Mat(1, 32, CV_8UC1, cv::Scalar(7));
  kf.map_points = {42};
  data.keyframes.push_back(kf);
  absl::StatusOr<std::unique_ptr<Map>> m = BuildMap(*camera, data);
  EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(m.status().message().find("keyframes[0].map_points[0]"), std::string::npos)
      << m.status();
  data.points.push_back({42, Eigen::Vector3d(1, 0, 0), cv::Mat(1, 32, CV_8UC1, cv::Scalar(7))});
  data.points.push_back({42, Eigen::Vector3d(2, 0, 0), cv::Mat(1, 32, CV_8UC1, cv::Scalar(7))});
  EXPECT_EQ(BuildMap(*camera, data).status().code(), absl::StatusCode::kAlreadyExists);
  data.points.pop_back();
  data.points[0].p_w.x() = std::nan("");
  m = BuildMap(*camera, data);
  EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(m.status().message().find("points[0]"), std::string::npos) << m.status();
  data.points[0].p_w.x() = 1.0;
  m = BuildMap(*camera, data);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ((*m)->num_keyframes(), 1u);
  EXPECT_EQ((*m)->point(42)->observations.size(), 1u);

  VisualOdometryOptions o;
  o.localization_only = true;  // without a vocabulary
  EXPECT_EQ(VisualOdometry::Create(o).status().code(), absl::StatusCode::kInvalidArgument);
  o.localization_only = false;
  o.vocabulary_path = "/nonexistent/voc.bowv";
  EXPECT_EQ(VisualOdometry::Create(o).status().code(), absl::StatusCode::kNotFound);
  o.vocabulary_path.clear();
  EXPECT_EQ(VisualOdometry::Create(o, **m).status().code(), absl::StatusCode::kInvalidArgument);
  o.relocalization.min_inliers = 3;
  absl::Status bad = VisualOdometry::Create(o).status();
  EXPECT_EQ(bad.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.message().find("relocalization.min_inliers"), std::string::npos) << bad;
}

}  // namespace
}  // namespace signmap::vslam
