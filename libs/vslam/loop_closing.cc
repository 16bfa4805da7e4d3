// Loop detection (BoW + consistency) and SE(3) geometric verification;
// the correction is in loop_correction.cc.
#include "libs/vslam/loop_closing.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <unordered_set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "libs/bow/bow_vector.h"
#include "libs/vslam/frame.h"
#include "libs/vslam/pose_optimizer.h"

namespace signmap::vslam {
namespace {

double RotationDeg(const Eigen::Matrix3d& R) {
  return Eigen::AngleAxisd(R).angle() * 180.0 / M_PI;
}

// A Frame view of a keyframe (features, grid, pose) with no associations.
Frame FrameOfKeyFrame(const PinholeCamera& camera, const KeyFrame& kf) {
  Frame f;
  f.index = kf.frame_index;
  f.stamp_s = kf.stamp_s;
  f.keypoints = kf.keypoints;
  f.uv = kf.uv;
  f.descriptors = kf.descriptors;
  f.pyramid = kf.pyramid;
  f.grid = FeatureGrid(camera, kf.uv);
  f.map_points.assign(kf.keypoints.size(), -1);
  f.T_cw = kf.T_cw;
  return f;
}

// Refines f->T_cw from its associations; drops the outliers. Returns inliers.
int RefineFrame(const PinholeCamera& camera, const Map& map, Frame* f) {
  std::vector<PoseObservation> obs;
  std::vector<int> idx;
  for (size_t i = 0; i < f->size(); ++i) {
    if (f->map_points[i] < 0) continue;
    const MapPoint* p = map.point(f->map_points[i]);
    if (p == nullptr) {
      f->map_points[i] = -1;
      continue;
    }
    obs.push_back({p->p_w, f->uv[i], f->pyramid.InvSigma2(f->keypoints[i].octave)});
    idx.push_back(static_cast<int>(i));
  }
  if (obs.size() < 6) return 0;
  const PoseRefineResult r = RefinePose(camera, obs, &f->T_cw);
  for (size_t k = 0; k < idx.size(); ++k)
    if (!r.inlier[k]) f->map_points[idx[k]] = -1;
  return r.inliers;
}

}  // namespace

absl::Status LoopClosingOptions::Validate() const {
  auto bad = [](const char* field, const char* what) {
    return absl::InvalidArgumentError(absl::StrCat("loop_closing.", field, ": ", what));
  };
  if (min_keyframes < 2) return bad("min_keyframes", "must be >= 2");
  if (recent_keyframes < 0) return bad("recent_keyframes", "must be >= 0");
  if (covisible_min_weight < 1) return bad("covisible_min_weight", "must be >= 1");
  if (consistency < 0) return bad("consistency", "must be >= 0");
  if (max_candidates < 1) return bad("max_candidates", "must be >= 1");
  if (max_distance < 0 || max_distance > 256) return bad("max_distance", "must be in [0, 256]");
  if (!(ratio > 0 && ratio <= 1)) return bad("ratio", "must be in (0, 1]");
  if (min_matches < 6) return bad("min_matches", "must be >= 6");
  if (!(pnp_threshold_px > 0)) return bad("pnp_threshold_px", "must be > 0");
  if (pnp_iterations < 1) return bad("pnp_iterations", "must be >= 1");
  if (min_pnp_inliers < 6) return bad("min_pnp_inliers", "must be >= 6");
  if (!(search_radius_px > 0)) return bad("search_radius_px", "must be > 0");
  if (loop_group_keyframes < 1) return bad("loop_group_keyframes", "must be >= 1");
  if (min_inliers < 6) return bad("min_inliers", "must be >= 6");
  if (!(max_correction_m > 0)) return bad("max_correction_m", "must be > 0");
  if (!(max_correction_deg > 0)) return bad("max_correction_deg", "must be > 0");
  if (!(fuse_radius_px > 0)) return bad("fuse_radius_px", "must be > 0");
  if (essential_min_weight < 1) return bad("essential_min_weight", "must be >= 1");
  if (pose_graph_iterations < 1) return bad("pose_graph_iterations", "must be >= 1");
  if (global_ba_iterations < 0) return bad("global_ba_iterations", "must be >= 0");
  if (!(visual_edge_sigma_m > 0) || !(visual_edge_sigma_rad > 0))
    return bad("visual_edge_sigma_m", "visual edge sigmas must be > 0");
  return absl::OkStatus();
}

absl::StatusOr<LoopVerification> VerifyLoopCandidate(const PinholeCamera& camera, const Map& map,
                                                     int64_t keyframe_id, int64_t candidate_id,
                                                     const LoopClosingOptions& o) {
  if (absl::Status s = o.Validate(); !s.ok()) return s;
  const KeyFrame* kf = map.keyframe(keyframe_id);
  const KeyFrame* cand = map.keyframe(candidate_id);
  if (kf == nullptr) return absl::NotFoundError(absl::StrCat("keyframe_id: no keyframe ", keyframe_id));
  if (cand == nullptr)
    return absl::NotFoundError(absl::StrCat("candidate_id: no keyframe ", candidate_id));
  LoopVerification v;
  // 1. Descriptor matches: each candidate map point to its best keypoint of
  // the current keyframe (ratio test), one point per keypoint.
  std::vector<int> best_dist(kf->keypoints.size(), 257);
  std::vector<int64_t> best_point(kf->keypoints.size(), -1);
  std::unordered_set<int64_t> seen;
  for (int64_t pid : cand->map_points) {
    if (pid < 0 || !seen.insert(pid).second) continue;
    const MapPoint* p = map.point(pid);
    if (p == nullptr) continue;
    const uint8_t* d = p->descriptor.ptr<uint8_t>(0);
    int best = 257, second = 257, bi = -1;
    for (int i = 0; i < kf->descriptors.rows; ++i) {
      const int dist = DescriptorDistance(d, kf->descriptors.ptr<uint8_t>(i));
      if (dist < best) {
        second = best;
        best = dist;
        bi = i;
      } else if (dist < second) {
        second = dist;
      }
    }
    if (bi < 0 || best > o.max_distance || best >= o.ratio * second) continue;
    if (best < best_dist[bi]) {
      best_dist[bi] = best;
      best_point[bi] = pid;
    }
  }
  Frame f = FrameOfKeyFrame(camera, *kf);
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  std::vector<int> kp_of;
  for (size_t i = 0; i < best_point.size(); ++i) {
    if (best_point[i] < 0) continue;
    const Eigen::Vector3d& p = map.point(best_point[i])->p_w;
    obj.emplace_back(p.x(), p.y(), p.z());
    img.emplace_back(kf->uv[i].x(), kf->uv[i].y());
    kp_of.push_back(static_cast<int>(i));
  }
  v.descriptor_matches = static_cast<int>(obj.size());
  if (v.descriptor_matches < o.min_matches) {
    v.reason = absl::StrFormat("%d descriptor matches < %d", v.descriptor_matches, o.min_matches);
    return v;
  }
  // 2. PnP + RANSAC (no prior), then refinement.
  std::vector<int> inliers;
  cv::Mat rvec, tvec;
  try {
    if (!cv::solvePnPRansac(obj, img, camera.K(), cv::noArray(), rvec, tvec, false,
                            o.pnp_iterations, o.pnp_threshold_px, 0.99, inliers,
                            cv::SOLVEPNP_EPNP)) {
      v.reason = "PnP RANSAC failed";
      return v;
    }
  } catch (const cv::Exception& e) {
    v.reason = absl::StrCat("PnP RANSAC failed: ", e.what());
    return v;
  }
  v.pnp_inliers = static_cast<int>(inliers.size());
  if (v.pnp_inliers < o.min_pnp_inliers) {
    v.reason = absl::StrFormat("%d PnP inliers < %d", v.pnp_inliers, o.min_pnp_inliers);
    return v;
  }
  f.T_cw = IsometryFromRvecTvec(rvec, tvec);
  if (!f.T_cw.matrix().allFinite()) {
    v.reason = "PnP pose not finite";
    return v;
  }
  for (int k : inliers) f.map_points[kp_of[k]] = best_point[kp_of[k]];
  int n = RefineFrame(camera, map, &f);
  if (n < o.min_pnp_inliers) {
    v.reason = absl::StrFormat("%d inliers after refinement < %d", n, o.min_pnp_inliers);
    return v;
  }
  // 3. Projection search of the candidate's group, refine again.
  std::vector<int64_t> group_points;
  {
    std::unordered_set<int64_t> pts;
    std::vector<int64_t> group = {candidate_id};
    for (const auto& [id, w] : map.Covisible(candidate_id, o.loop_group_keyframes - 1))
      group.push_back(id);
    for (int64_t g : group)
      for (int64_t pid : map.keyframe(g)->map_points)
        if (pid >= 0 && pts.insert(pid).second) group_points.push_back(pid);
  }
  // Points already matched must not be matched twice.
  std::unordered_set<int64_t> matched(f.map_points.begin(), f.map_points.end());
  std::vector<int64_t> unmatched;
  for (int64_t pid : group_points)
    if (!matched.count(pid)) unmatched.push_back(pid);
  ProjectionSearchOptions search;
  search.radius_px = o.search_radius_px;
  SearchByProjection(camera, map, unmatched, search, &f);
  n = RefineFrame(camera, map, &f);
  v.inliers = n;
  v.T_cw = f.T_cw;
  for (size_t i = 0; i < f.size(); ++i)
    if (f.map_points[i] >= 0) v.matches.emplace_back(static_cast<int>(i), f.map_points[i]);
  if (n < o.min_inliers) {
    v.reason = absl::StrFormat("%d inliers after projection search < %d", n, o.min_inliers);
    return v;
  }
  const Eigen::Isometry3d correction = v.T_cw.inverse() * kf->T_cw;  // T_wc_new · T_wc_old⁻¹
  const double dt = correction.translation().norm();
  const double dr = RotationDeg(correction.linear());
  if (dt > o.max_correction_m || dr > o.max_correction_deg) {
    v.reason = absl::StrFormat("correction %.2f m / %.1f deg beyond %.2f m / %.1f deg", dt, dr,
                               o.max_correction_m, o.max_correction_deg);
    return v;
  }
  v.ok = true;
  return v;
}

void LoopCloser::Reset() {
  groups_.clear();
  last_loop_keyframe_ = -1;
}

LoopClosureEvent LoopCloser::ProcessKeyFrame(const PinholeCamera& camera, int64_t kf_id,
                                             const bow::KeyframeDatabase* db,
                                             const LocalBaOptions* ba, Map* map) {
  const auto t0 = std::chrono::steady_clock::now();
  LoopClosureEvent ev;
  ev.keyframe_id = kf_id;
  auto finish = [&]() {
    ev.time_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return ev;
  };
  const KeyFrame* kf = map->keyframe(kf_id);
  if (!options.enabled) {
    ev.reason = "loop closing disabled";
    return finish();
  }
  if (db == nullptr || kf == nullptr || kf->bow.empty()) {
    ev.reason = "no keyframe database or BoW vector";
    return finish();
  }
  if (static_cast<int>(map->num_keyframes()) < options.min_keyframes ||
      (last_loop_keyframe_ >= 0 && kf_id - last_loop_keyframe_ < options.min_keyframes_between_loops)) {
    groups_.clear();
    ev.reason = "too few keyframes (since the last loop)";
    return finish();
  }
  ev.checked = true;
  // Lowest score among the connected keyframes; exclusion set.
  std::set<int64_t> exclude = {kf_id};
  for (const auto& [id, w] : map->Covisible(kf_id)) exclude.insert(id);
  double min_score = 1.0;
  int connected = 0;
  for (const auto& [id, w] : map->Covisible(kf_id, 0, options.covisible_min_weight)) {
    const KeyFrame* c = map->keyframe(id);
    if (c == nullptr || c->bow.empty()) continue;
    min_score = std::min(min_score, bow::L1Score(kf->bow, c->bow));
    ++connected;
  }
  if (connected == 0) {
    groups_.clear();
    ev.reason = "no connected keyframes";
    return finish();
  }
  bow::QueryOptions q;
  q.max_results = options.max_candidates;
  q.min_score = std::clamp(min_score, 0.0, 1.0);
  const int64_t newest_allowed = kf_id - options.recent_keyframes;
  q.filter = [&](bow::KeyframeId id) {
    const int64_t i = static_cast<int64_t>(id);
    return i < newest_allowed && !exclude.count(i);
  };
  absl::StatusOr<std::vector<bow::KeyframeMatch>> matches = db->Query(kf->bow, q);
  if (!matches.ok()) {
    ev.reason = absl::StrCat("BoW query: ", matches.status().message());
    return finish();
  }
  ev.candidates = static_cast<int>(matches->size());
  // Consistency with the previous keyframe's candidate groups.
  std::vector<Group> current;
  std::vector<std::pair<int64_t, double>> accepted;
  std::vector<bool> consistent_previous(groups_.size(), false);
  for (const bow::KeyframeMatch& m : *matches) {
    const int64_t cid = static_cast<int64_t>(m.keyframe_id);
    if (map->keyframe(cid) == nullptr) continue;
    std::set<int64_t> group = {cid};
    for (const auto& [id, w] : map->Covisible(cid)) group.insert(id);
    bool enough = false, consistent_some = false;
    for (size_t g = 0; g < groups_.size(); ++g) {
      bool shares = false;
      for (int64_t id : group)
        if (groups_[g].keyframes.count(id)) {
          shares = true;
          break;
        }
      if (!shares) continue;
      consistent_some = true;
      const int c = groups_[g].consistency + 1;
      if (!consistent_previous[g]) {
        current.push_back({group, c});
        consistent_previous[g] = true;
      }
      if (c >= options.consistency && !enough) {
        accepted.emplace_back(cid, m.score);
        enough = true;
      }
    }
    if (!consistent_some) {
      current.push_back({group, 0});
      if (options.consistency == 0) accepted.emplace_back(cid, m.score);
    }
  }
  groups_ = std::move(current);
  ev.consistent_candidates = static_cast<int>(accepted.size());
  if (accepted.empty()) {
    ev.reason = ev.candidates == 0 ? "no BoW candidates" : "no consistent candidate yet";
    return finish();
  }
  std::string why;
  for (const auto& [cid, score] : accepted) {
    absl::StatusOr<LoopVerification> v = VerifyLoopCandidate(camera, *map, kf_id, cid, options);
    if (!v.ok()) {
      why = std::string(v.status().message());
      continue;
    }
    if (!v->ok) {
      why = absl::StrCat("keyframe ", cid, ": ", v->reason);
      continue;
    }
    ev.detected = true;
    ev.loop_keyframe_id = cid;
    ev.bow_score = score;
    ev.inliers = v->inliers;
    absl::StatusOr<LoopCorrectionStats> c = CorrectLoop(camera, kf_id, cid, *v, options, ba, map);
    if (!c.ok()) {
      why = absl::StrCat("correction failed: ", c.status().message());
      break;
    }
    ev.closed = true;
    ev.correction_stats = *c;
    ev.correction_m = c->correction.translation().norm();
    ev.correction_deg = RotationDeg(c->correction.linear());
    groups_.clear();
    last_loop_keyframe_ = kf_id;
    ++loops_closed_;
    return finish();
  }
  ev.reason = absl::StrCat("verification failed: ", why);
  return finish();
}

}  // namespace signmap::vslam
