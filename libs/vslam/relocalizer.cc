#include "libs/vslam/relocalizer.h"

#include <algorithm>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <set>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "libs/vslam/pose_optimizer.h"

namespace signmap::vslam {
namespace {

// Best map-point match per frame keypoint (ORB-SLAM's SearchByBoW without the
// rotation histogram): candidate keypoints with a map point are compared with
// the frame keypoints filed under the same vocabulary node.
std::vector<int64_t> MatchKeyframeByBow(const Map& map, const KeyFrame& kf, const Frame& frame,
                                        const RelocalizerOptions& o) {
  std::vector<int64_t> match(frame.size(), -1);
  std::vector<int> match_dist(frame.size(), 257);
  auto try_point = [&](int kf_index, const std::vector<uint32_t>* frame_features) {
    const int64_t pid = kf.map_points[kf_index];
    if (pid < 0) return;
    const MapPoint* p = map.point(pid);
    if (p == nullptr) return;
    const uint8_t* d = p->descriptor.ptr<uint8_t>(0);
    int best = 257, second = 257, bi = -1;
    auto consider = [&](int i) {
      const int dist = DescriptorDistance(d, frame.descriptors.ptr<uint8_t>(i));
      if (dist < best) {
        second = best;
        best = dist;
        bi = i;
      } else if (dist < second) {
        second = dist;
      }
    };
    if (frame_features != nullptr) {
      for (uint32_t i : *frame_features) consider(static_cast<int>(i));
    } else {
      for (int i = 0; i < static_cast<int>(frame.size()); ++i) consider(i);
    }
    if (bi < 0 || best > o.max_distance || best > o.ratio * second) return;
    if (best < match_dist[bi]) {
      match_dist[bi] = best;
      match[bi] = pid;
    }
  };
  if (kf.bow_features.empty() || frame.bow_features.empty()) {
    for (int k = 0; k < static_cast<int>(kf.map_points.size()); ++k) try_point(k, nullptr);
  } else {
    auto a = kf.bow_features.begin();
    auto b = frame.bow_features.begin();
    while (a != kf.bow_features.end() && b != frame.bow_features.end()) {
      if (a->node < b->node) {
        ++a;
      } else if (b->node < a->node) {
        ++b;
      } else {
        for (uint32_t k : a->features) try_point(static_cast<int>(k), &b->features);
        ++a;
        ++b;
      }
    }
  }
  // One point, one keypoint: keep the closest keypoint per point.
  std::map<int64_t, std::pair<int, int>> best_of_point;
  for (size_t i = 0; i < match.size(); ++i) {
    if (match[i] < 0) continue;
    auto it = best_of_point.find(match[i]);
    if (it == best_of_point.end() || match_dist[i] < it->second.first) {
      if (it != best_of_point.end()) match[it->second.second] = -1;
      best_of_point[match[i]] = {match_dist[i], static_cast<int>(i)};
    } else {
      match[i] = -1;
    }
  }
  return match;
}

// Refines *T with the frame's current matches; drops the outliers.
int Refine(const PinholeCamera& camera, const Map& map, Frame* frame, Eigen::Isometry3d* T) {
  std::vector<PoseObservation> obs;
  std::vector<int> idx;
  for (size_t i = 0; i < frame->size(); ++i) {
    if (frame->map_points[i] < 0) continue;
    obs.push_back({map.point(frame->map_points[i])->p_w, frame->uv[i],
                   frame->pyramid.InvSigma2(frame->keypoints[i].octave)});
    idx.push_back(static_cast<int>(i));
  }
  if (obs.size() < 6) return 0;
  const PoseRefineResult r = RefinePose(camera, obs, T);
  for (size_t k = 0; k < idx.size(); ++k)
    if (!r.inlier[k]) frame->map_points[idx[k]] = -1;
  return r.inliers;
}

struct Attempt {
  int inliers = 0;
  Eigen::Isometry3d T_cw = Eigen::Isometry3d::Identity();
  std::vector<int64_t> map_points;
  std::string why;  // when it failed
};

Attempt TryCandidate(const PinholeCamera& camera, const Map& map, const KeyFrame& kf,
                     const RelocalizerOptions& o, const Frame& query) {
  Attempt a;
  Frame frame = query;  // map_points / T_cw are scratch
  frame.map_points = MatchKeyframeByBow(map, kf, frame, o);
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  std::vector<int> kp_of;
  for (size_t i = 0; i < frame.size(); ++i) {
    if (frame.map_points[i] < 0) continue;
    const Eigen::Vector3d& p = map.point(frame.map_points[i])->p_w;
    obj.emplace_back(p.x(), p.y(), p.z());
    img.emplace_back(frame.uv[i].x(), frame.uv[i].y());
    kp_of.push_back(static_cast<int>(i));
  }
  if (static_cast<int>(obj.size()) < o.min_matches) {
    a.why = absl::StrFormat("%d matches", obj.size());
    return a;
  }
  std::vector<int> inliers;
  cv::Mat rvec, tvec;
  bool solved = false;
  try {
    solved = cv::solvePnPRansac(obj, img, camera.K(), cv::noArray(), rvec, tvec, false,
                                o.pnp_iterations, static_cast<float>(o.pnp_threshold_px), 0.99,
                                inliers, cv::SOLVEPNP_EPNP);
  } catch (const cv::Exception&) {
    solved = false;
  }
  if (!solved || static_cast<int>(inliers.size()) < o.min_pnp_inliers) {
    a.why = absl::StrFormat("%d matches, %d PnP inliers", obj.size(), inliers.size());
    return a;
  }
  Eigen::Isometry3d T = IsometryFromRvecTvec(rvec, tvec);
  if (!T.matrix().allFinite()) {
    a.why = "PnP pose not finite";
    return a;
  }
  // Keep only the PnP inliers, refine.
  std::vector<int64_t> kept(frame.size(), -1);
  for (int k : inliers) kept[kp_of[k]] = frame.map_points[kp_of[k]];
  frame.map_points = kept;
  int n = Refine(camera, map, &frame, &T);
  if (n < o.min_pnp_inliers) {
    a.why = absl::StrFormat("%d PnP inliers, %d after refinement", inliers.size(), n);
    return a;
  }
  // More matches from the candidate's local map, projected with the pose.
  std::set<int64_t> local;
  std::vector<int64_t> kfs = {kf.id};
  for (const auto& [id, w] : map.Covisible(kf.id, std::max(0, o.local_keyframes - 1)))
    kfs.push_back(id);
  const std::set<int64_t> matched(frame.map_points.begin(), frame.map_points.end());
  for (int64_t id : kfs)
    for (int64_t pid : map.keyframe(id)->map_points)
      if (pid >= 0 && !matched.count(pid)) local.insert(pid);
  frame.T_cw = T;
  ProjectionSearchOptions search;
  search.radius_px = o.search_radius_px;
  SearchByProjection(camera, map, std::vector<int64_t>(local.begin(), local.end()), search, &frame);
  n = Refine(camera, map, &frame, &T);
  if (n < o.min_inliers && n >= o.min_pnp_inliers) {
    // ORB-SLAM's second, narrower pass with the better pose.
    frame.T_cw = T;
    search.radius_px = 3.0;
    const std::set<int64_t> matched2(frame.map_points.begin(), frame.map_points.end());
    std::vector<int64_t> rest;
    for (int64_t pid : local)
      if (!matched2.count(pid)) rest.push_back(pid);
    SearchByProjection(camera, map, rest, search, &frame);
    n = Refine(camera, map, &frame, &T);
  }
  a.inliers = n;
  a.T_cw = T;
  a.map_points = std::move(frame.map_points);
  a.why = absl::StrFormat("%d PnP inliers, %d final", inliers.size(), n);
  return a;
}

}  // namespace

absl::Status RelocalizerOptions::Validate() const {
  if (max_candidates < 1)
    return absl::InvalidArgumentError("relocalization.max_candidates: must be >= 1");
  if (!(min_score >= 0.0 && min_score <= 1.0))
    return absl::InvalidArgumentError("relocalization.min_score: must be in [0, 1]");
  if (min_matches < 6)
    return absl::InvalidArgumentError("relocalization.min_matches: must be >= 6");
  if (max_distance < 0 || max_distance > 256)
    return absl::InvalidArgumentError("relocalization.max_distance: must be in [0, 256]");
  if (!(ratio > 0.0 && ratio <= 1.0))
    return absl::InvalidArgumentError("relocalization.ratio: must be in (0, 1]");
  if (!(pnp_threshold_px > 0) || pnp_iterations < 1)
    return absl::InvalidArgumentError(
        "relocalization.pnp_threshold_px / pnp_iterations: must be > 0");
  if (min_pnp_inliers < 6)
    return absl::InvalidArgumentError("relocalization.min_pnp_inliers: must be >= 6");
  if (!(search_radius_px > 0))
    return absl::InvalidArgumentError("relocalization.search_radius_px: must be > 0");
  if (local_keyframes < 1)
    return absl::InvalidArgumentError("relocalization.local_keyframes: must be >= 1");
  if (min_inliers < min_pnp_inliers)
    return absl::InvalidArgumentError("relocalization.min_inliers: must be >= min_pnp_inliers");
  return absl::OkStatus();
}

absl::StatusOr<RelocalizationResult> Relocalize(const PinholeCamera& camera, const Map& map,
                                                const bow::KeyframeDatabase& database,
                                                const RelocalizerOptions& options, Frame* frame) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  RelocalizationResult result;
  std::fill(frame->map_points.begin(), frame->map_points.end(), -1);
  if (frame->bow.empty()) {
    result.reason = "relocalization failed: the frame has no bag-of-words vector (no features)";
    return result;
  }
  bow::QueryOptions q;
  q.max_results = options.max_candidates;
  q.min_score = options.min_score;
  absl::StatusOr<std::vector<bow::KeyframeMatch>> cands = database.Query(frame->bow, q);
  if (!cands.ok()) return cands.status();
  result.candidates = static_cast<int>(cands->size());
  if (cands->empty()) {
    result.reason = "relocalization failed: no candidate keyframe shares a word with the frame";
    return result;
  }
  Attempt best;
  int64_t best_kf = -1;
  double best_score = 0.0;
  std::string tried;
  for (const bow::KeyframeMatch& c : *cands) {
    const KeyFrame* kf = map.keyframe(static_cast<int64_t>(c.keyframe_id));
    if (kf == nullptr) continue;
    Attempt a = TryCandidate(camera, map, *kf, options, *frame);
    if (tried.size() < 200)
      absl::StrAppend(&tried, tried.empty() ? "" : "; ", "kf ", kf->id, ": ", a.why);
    if (a.inliers > best.inliers) {
      best = std::move(a);
      best_kf = kf->id;
      best_score = c.score;
    }
    // A clear winner: stop early (ORB-SLAM stops at the first success).
    if (best.inliers >= 2 * options.min_inliers) break;
  }
  result.inliers = best.inliers;
  if (best_kf < 0 || best.inliers < options.min_inliers) {
    result.reason =
        absl::StrFormat("relocalization failed: best of %d candidates has %d inliers < %d (%s)",
                        cands->size(), best.inliers, options.min_inliers, tried);
    return result;
  }
  result.ok = true;
  result.keyframe_id = best_kf;
  result.bow_score = best_score;
  result.T_cw = best.T_cw;
  frame->T_cw = best.T_cw;
  frame->map_points = std::move(best.map_points);
  return result;
}

}  // namespace signmap::vslam
