// Loop correction (loop_closing.h step 3): rigid move of the current group,
// fusion of duplicated points, essential-graph optimization in SE(3)
// (libs/optim), map points moved with their reference keyframes.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include "absl/strings/str_cat.h"
#include "libs/vslam/loop_closing.h"

#include "libs/optim/pose_graph.h"

namespace signmap::vslam {
namespace {

Eigen::Isometry3d Twc(const KeyFrame& kf) { return kf.T_cw.inverse(); }

// Replaces point `old_id` by `keep_id` everywhere (keep's observation wins
// in a keyframe that sees both). Returns false when either is missing.
bool ReplacePoint(Map* map, int64_t old_id, int64_t keep_id) {
  if (old_id == keep_id) return false;
  MapPoint* old_p = map->point(old_id);
  MapPoint* keep = map->point(keep_id);
  if (old_p == nullptr || keep == nullptr) return false;
  const std::map<int64_t, int> obs = old_p->observations;
  const int visible = old_p->visible, found = old_p->found;
  for (const auto& [kf_id, idx] : obs) {
    if (map->point(keep_id)->observations.count(kf_id)) continue;
    map->AddObservation(keep_id, kf_id, idx);  // unlinks old from that keypoint
  }
  map->ErasePoint(old_id);
  keep = map->point(keep_id);
  keep->visible += visible;
  keep->found += found;
  map->UpdatePoint(keep_id);
  return true;
}

// Projects `point_ids` into keyframe `kf_id` and fuses: a keypoint whose
// descriptor matches (<= max_distance bits, in the fuse window) gets the
// point; its previous point, if any, is replaced by it.
void FuseIntoKeyFrame(const PinholeCamera& camera, Map* map, int64_t kf_id,
                      const std::vector<int64_t>& point_ids, double radius_px, int max_distance,
                      LoopCorrectionStats* stats) {
  const KeyFrame* kf = map->keyframe(kf_id);
  if (kf == nullptr) return;
  const FeatureGrid grid(camera, kf->uv);
  const Eigen::Vector3d centre = kf->CameraCentre();
  const double log_scale = std::log(static_cast<double>(kf->pyramid.scale_factor));
  // Decide all fusions first, then apply (the map changes while applying).
  std::vector<std::pair<int, int64_t>> todo;  // keypoint, point
  std::vector<int> taken(kf->keypoints.size(), 0);
  for (int64_t pid : point_ids) {
    const MapPoint* p = map->point(pid);
    if (p == nullptr || p->observations.count(kf_id)) continue;
    const Eigen::Vector3d pc = kf->T_cw * p->p_w;
    if (pc.z() <= 0.05) continue;
    const Eigen::Vector2d uv = camera.Project(pc);
    if (!camera.InImage(uv)) continue;
    const double dist = (p->p_w - centre).norm();
    if (dist < 0.8 * p->min_distance_m || dist > 1.2 * p->max_distance_m) continue;
    const int level = std::clamp(
        static_cast<int>(std::ceil(std::log(p->max_distance_m / dist) / log_scale)), 0,
        kf->pyramid.num_levels - 1);
    const double radius = radius_px * kf->pyramid.Scale(level);
    int best = 257, bi = -1;
    for (int i : grid.InRadius(uv, radius, kf->keypoints, kf->uv, std::max(0, level - 1),
                               level + 1)) {
      const int d = DescriptorDistance(p->descriptor.ptr<uint8_t>(0), kf->descriptors.ptr<uint8_t>(i));
      if (d < best) {
        best = d;
        bi = i;
      }
    }
    if (bi < 0 || best > max_distance || taken[bi]) continue;
    taken[bi] = 1;
    todo.emplace_back(bi, pid);
  }
  for (const auto& [i, pid] : todo) {
    KeyFrame* k = map->keyframe(kf_id);
    if (map->point(pid) == nullptr || map->point(pid)->observations.count(kf_id)) continue;
    const int64_t existing = k->map_points[i];
    if (existing >= 0 && map->point(existing) != nullptr) {
      if (ReplacePoint(map, existing, pid)) ++stats->fused_points;
    } else {
      map->AddObservation(pid, kf_id, i);
      map->UpdatePoint(pid);
      ++stats->added_observations;
    }
  }
}

}  // namespace

absl::StatusOr<LoopCorrectionStats> CorrectLoop(const PinholeCamera& camera, int64_t kf_id,
                                                int64_t cand_id, const LoopVerification& v,
                                                const LoopClosingOptions& o,
                                                const LocalBaOptions* ba, Map* map) {
  if (absl::Status s = o.Validate(); !s.ok()) return s;
  if (map->keyframe(kf_id) == nullptr)
    return absl::NotFoundError(absl::StrCat("keyframe_id: no keyframe ", kf_id));
  if (map->keyframe(cand_id) == nullptr)
    return absl::NotFoundError(absl::StrCat("candidate_id: no keyframe ", cand_id));
  if (!v.ok || !v.T_cw.matrix().allFinite())
    return absl::InvalidArgumentError("verification: not a successful verification");
  LoopCorrectionStats stats;
  // Original poses (T_wc) of every keyframe.
  std::map<int64_t, Eigen::Isometry3d> original;
  for (const auto& [id, kf] : map->keyframes()) original[id] = Twc(kf);
  // Essential-graph covisibility edges as before the fusion.
  std::set<std::pair<int64_t, int64_t>> covis_edges;
  for (const auto& [id, kf] : map->keyframes())
    for (const auto& [other, w] : map->Covisible(id, 0, o.essential_min_weight))
      covis_edges.insert({std::min(id, other), std::max(id, other)});
  // 1. Current group: moved rigidly by the correction.
  const Eigen::Isometry3d C = v.T_cw.inverse() * map->keyframe(kf_id)->T_cw;
  std::set<int64_t> current = {kf_id};
  for (const auto& [id, w] : map->Covisible(kf_id, 0, o.covisible_min_weight)) current.insert(id);
  std::set<int64_t> loop_group = {cand_id};
  for (const auto& [id, w] : map->Covisible(cand_id, o.loop_group_keyframes - 1))
    loop_group.insert(id);
  for (int64_t id : loop_group) current.erase(id);  // the loop side stays where it is
  current.insert(kf_id);
  std::unordered_map<int64_t, int64_t> reference;  // point → keyframe that corrects it
  for (int64_t id : current) {
    KeyFrame* kf = map->keyframe(id);
    for (int64_t pid : kf->map_points) {
      if (pid < 0 || reference.count(pid)) continue;
      MapPoint* p = map->point(pid);
      if (p == nullptr) continue;
      p->p_w = C * p->p_w;
      reference[pid] = id;
    }
  }
  for (int64_t id : current) map->keyframe(id)->T_cw = (C * original[id]).inverse();
  // 2. Fusion: the verified matches, then the loop group's points projected
  // into the current group.
  std::vector<int64_t> loop_points;
  {
    std::unordered_set<int64_t> seen;
    for (int64_t g : loop_group)
      for (int64_t pid : map->keyframe(g)->map_points)
        if (pid >= 0 && seen.insert(pid).second) loop_points.push_back(pid);
  }
  for (const auto& [i, pid] : v.matches) {
    KeyFrame* kf = map->keyframe(kf_id);
    if (map->point(pid) == nullptr || i < 0 || i >= static_cast<int>(kf->map_points.size())) continue;
    if (map->point(pid)->observations.count(kf_id)) continue;
    const int64_t existing = kf->map_points[i];
    if (existing >= 0 && map->point(existing) != nullptr) {
      if (ReplacePoint(map, existing, pid)) ++stats.fused_points;
    } else {
      map->AddObservation(pid, kf_id, i);
      map->UpdatePoint(pid);
      ++stats.added_observations;
    }
  }
  for (int64_t id : current)
    FuseIntoKeyFrame(camera, map, id, loop_points, o.fuse_radius_px, o.max_distance, &stats);
  // 3. Essential graph.
  std::vector<int64_t> ids;
  std::map<int64_t, int> node_of;
  optim::PoseGraph3D graph;
  for (const auto& [id, kf] : map->keyframes()) {
    node_of[id] = static_cast<int>(ids.size());
    ids.push_back(id);
    graph.nodes.push_back({Twc(kf), false});
  }
  graph.nodes[0].fixed = true;  // the oldest keyframe holds the gauge
  std::set<std::pair<int64_t, int64_t>> used;
  auto information = [](double sigma_m, double sigma_rad) {
    Eigen::Matrix<double, 6, 1> d;
    const double it = 1.0 / (sigma_m * sigma_m), ir = 1.0 / (sigma_rad * sigma_rad);
    d << it, it, it, ir, ir, ir;
    return Eigen::Matrix<double, 6, 6>(d.asDiagonal());
  };
  const Eigen::Matrix<double, 6, 6> visual_info = information(o.visual_edge_sigma_m, o.visual_edge_sigma_rad);
  auto add_edge = [&](int64_t a, int64_t b, const Eigen::Isometry3d& T_ab) {
    if (a == b || !node_of.count(a) || !node_of.count(b)) return false;
    if (!used.insert({std::min(a, b), std::max(a, b)}).second) return false;
    optim::PoseGraphEdge3D e;
    e.from = node_of[a];
    e.to = node_of[b];
    e.T_from_to = T_ab;
    e.information = visual_info;
    e.robust = false;
    graph.edges.push_back(e);
    return true;
  };
  // Loop edges first: the new connections between the current and the loop
  // side, measured with the corrected poses.
  auto now = [&](int64_t id) { return Twc(*map->keyframe(id)); };
  add_edge(kf_id, cand_id, now(kf_id).inverse() * now(cand_id));
  for (int64_t a : current) {
    for (const auto& [b, w] : map->Covisible(a, 0, o.covisible_min_weight)) {
      if (current.count(b)) continue;
      if (covis_edges.count({std::min(a, b), std::max(a, b)})) continue;
      if (add_edge(a, b, now(a).inverse() * now(b))) ++stats.loop_edges;
    }
  }
  stats.loop_edges += 1;
  // Spanning chain and covisibility edges with the original relative poses.
  for (size_t k = 1; k < ids.size(); ++k)
    add_edge(ids[k - 1], ids[k], original[ids[k - 1]].inverse() * original[ids[k]]);
  for (const auto& [a, b] : covis_edges) add_edge(a, b, original[a].inverse() * original[b]);
  // Wheel-odometry edges between consecutive keyframes: the odometry
  // increment (metric, no visual scale drift) with the noise model of local
  // BA when its odometry edges are on, else the priors' relative pose with
  // the fixed σ of `o`.
  const bool model_edges = ba != nullptr && ba->odometry_edges;
  if (model_edges || (o.odometry_edge_sigma_m > 0 && o.odometry_edge_sigma_rad > 0)) {
    const Eigen::Matrix<double, 6, 6> info = information(
        std::max(o.odometry_edge_sigma_m, 1e-6), std::max(o.odometry_edge_sigma_rad, 1e-6));
    for (size_t k = 1; k < ids.size(); ++k) {
      const KeyFrame* a = map->keyframe(ids[k - 1]);
      const KeyFrame* b = map->keyframe(ids[k]);
      if (!a->has_odometry_prior || !b->has_odometry_prior) continue;
      if (ba != nullptr && ba->odometry_breaks.count(ids[k])) continue;  // relocalized
      optim::PoseGraphEdge3D e;
      e.from = static_cast<int>(k - 1);
      e.to = static_cast<int>(k);
      if (model_edges) {
        const OdometryIncrement inc = OdometryCameraIncrement(a->odometry, b->odometry, *ba);
        e.T_from_to = inc.T_c1_c2;
        // local_ba.h orders rotation first, the pose graph translation first.
        Eigen::Matrix<double, 6, 6> P = Eigen::Matrix<double, 6, 6>::Zero();
        P.topRightCorner<3, 3>().setIdentity();
        P.bottomLeftCorner<3, 3>().setIdentity();
        e.information = P * inc.information * P.transpose();
      } else {
        e.T_from_to = a->T_cw_odometry * b->T_cw_odometry.inverse();
        e.information = info;
      }
      e.robust = false;
      graph.edges.push_back(e);
    }
  }
  stats.graph_nodes = static_cast<int>(graph.nodes.size());
  stats.graph_edges = static_cast<int>(graph.edges.size());
  // Values at the start of the optimization (current group corrected).
  std::vector<Eigen::Isometry3d> before;
  for (const auto& n : graph.nodes) before.push_back(n.T_world_node);
  optim::PoseGraphOptions po;
  po.max_iterations = o.pose_graph_iterations;
  absl::StatusOr<optim::PoseGraphSummary> s = optim::OptimizePoseGraph(graph, po);
  if (!s.ok()) return s.status();
  stats.initial_chi2 = s->initial_chi2;
  stats.final_chi2 = s->final_chi2;
  // 4. Apply: keyframes, their odometry priors, points with their reference.
  std::unordered_map<int64_t, Eigen::Isometry3d> delta;  // T_wc_after · T_wc_before⁻¹
  for (size_t k = 0; k < ids.size(); ++k) {
    KeyFrame* kf = map->keyframe(ids[k]);
    delta[ids[k]] = graph.nodes[k].T_world_node * before[k].inverse();
    kf->T_cw = graph.nodes[k].T_world_node.inverse();
    const Eigen::Isometry3d total = graph.nodes[k].T_world_node * original[ids[k]].inverse();
    if (kf->has_odometry_prior) kf->T_cw_odometry = kf->T_cw_odometry * total.inverse();
  }
  for (auto& [pid, p] : map->mutable_points()) {
    int64_t ref = -1;
    auto it = reference.find(pid);
    if (it != reference.end() && delta.count(it->second)) {
      ref = it->second;
    } else if (delta.count(p.first_keyframe) && p.observations.count(p.first_keyframe)) {
      ref = p.first_keyframe;
    } else if (!p.observations.empty()) {
      ref = p.observations.begin()->first;
    }
    if (ref < 0 || !delta.count(ref)) continue;
    p.p_w = delta[ref] * p.p_w;
    ++stats.moved_points;
  }
  for (auto& [pid, p] : map->mutable_points()) map->UpdatePoint(pid);
  stats.correction = Twc(*map->keyframe(kf_id)) * original[kf_id].inverse();
  if (o.global_ba_iterations > 0 && ba != nullptr) {
    absl::StatusOr<LocalBaStats> b = GlobalBundleAdjust(camera, *ba, o.global_ba_iterations, map);
    if (b.ok()) {
      stats.global_ba_ran = true;
      stats.correction = Twc(*map->keyframe(kf_id)) * original[kf_id].inverse();
    }
  } else if (o.local_ba_after && ba != nullptr) {
    absl::StatusOr<LocalBaStats> b = LocalBundleAdjust(camera, kf_id, *ba, map);
    if (b.ok()) stats.correction = Twc(*map->keyframe(kf_id)) * original[kf_id].inverse();
  }
  return stats;
}

}  // namespace signmap::vslam
