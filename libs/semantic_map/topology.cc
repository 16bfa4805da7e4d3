#include "libs/semantic_map/topology.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <utility>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"

namespace signmap::semantic_map {
namespace {

using Vec = Eigen::Vector2d;

// Distance of p from segment ab, and the parameter t of its projection
// (unclamped; 0 at a, 1 at b).
std::pair<double, double> Project(const Vec& p, const Vec& a, const Vec& b) {
  const Vec ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? (p - a).dot(ab) / len2 : 0.0;
  const double tc = std::clamp(t, 0.0, 1.0);
  return {(p - (a + tc * ab)).norm(), t};
}

// Douglas–Peucker on points[first..last]; marks kept indices.
void Simplify(const std::vector<Vec>& points, size_t first, size_t last, double tolerance,
              std::vector<bool>* keep) {
  // Iterative to bound the stack on long trajectories.
  std::vector<std::pair<size_t, size_t>> stack = {{first, last}};
  while (!stack.empty()) {
    const auto [lo, hi] = stack.back();
    stack.pop_back();
    double worst = -1.0;
    size_t worst_index = lo;
    for (size_t i = lo + 1; i < hi; ++i) {
      const double d = Project(points[i], points[lo], points[hi]).first;
      if (d > worst) {
        worst = d;
        worst_index = i;
      }
    }
    if (worst > tolerance) {
      (*keep)[worst_index] = true;
      stack.push_back({lo, worst_index});
      stack.push_back({worst_index, hi});
    }
  }
}

double TurnAngle(const Vec& prev, const Vec& at, const Vec& next) {
  const Vec in = at - prev, out = next - at;
  const double cross = in.x() * out.y() - in.y() * out.x();
  return std::abs(std::atan2(cross, in.dot(out)));
}

}  // namespace

absl::Status TopologyOptions::Validate() const {
  auto positive = [](const char* name, double v) {
    return std::isfinite(v) && v > 0.0
               ? absl::OkStatus()
               : absl::InvalidArgumentError(absl::StrCat(name, ": must be finite and > 0"));
  };
  RETURN_IF_ERROR(positive("simplify_tolerance_m", simplify_tolerance_m));
  RETURN_IF_ERROR(positive("min_turn_rad", min_turn_rad));
  RETURN_IF_ERROR(positive("merge_radius_m", merge_radius_m));
  RETURN_IF_ERROR(positive("max_door_distance_m", max_door_distance_m));
  RETURN_IF_ERROR(positive("on_segment_tolerance_m", on_segment_tolerance_m));
  if (!(u_turn_rad > min_turn_rad && u_turn_rad <= M_PI)) {
    return absl::InvalidArgumentError("u_turn_rad: must be in (min_turn_rad, pi]");
  }
  if (keyframes_per_node < 0) return absl::InvalidArgumentError("keyframes_per_node: negative");
  return absl::OkStatus();
}

absl::StatusOr<TopologicalGraph> BuildTopologicalGraph(
    const std::vector<TrajectoryPoint>& trajectory, const std::vector<DoorSighting>& doors,
    const TopologyOptions& options) {
  RETURN_IF_ERROR(options.Validate());
  // Distinct consecutive positions (a parked robot repeats its position).
  std::vector<Vec> points;
  for (size_t i = 0; i < trajectory.size(); ++i) {
    if (!trajectory[i].position_m.allFinite()) {
      return absl::InvalidArgumentError(absl::StrCat("trajectory[", i, "]: position not finite"));
    }
    if (points.empty() || (points.back() - trajectory[i].position_m).norm() > 1e-6) {
      points.push_back(trajectory[i].position_m);
    }
  }
  for (size_t i = 0; i < doors.size(); ++i) {
    if (!doors[i].position_m.allFinite()) {
      return absl::InvalidArgumentError(absl::StrCat("doors[", i, "]: position not finite"));
    }
  }
  if (points.size() < 2) {
    return absl::FailedPreconditionError("the trajectory needs at least two distinct positions");
  }

  // 1. Simplify, then drop gentle turns until none is left.
  std::vector<bool> keep(points.size(), false);
  keep.front() = keep.back() = true;
  Simplify(points, 0, points.size() - 1, options.simplify_tolerance_m, &keep);
  std::vector<Vec> vertices;
  for (size_t i = 0; i < points.size(); ++i) {
    if (keep[i]) vertices.push_back(points[i]);
  }
  for (bool changed = true; changed && vertices.size() > 2;) {
    changed = false;
    for (size_t i = 1; i + 1 < vertices.size(); ++i) {
      if (TurnAngle(vertices[i - 1], vertices[i], vertices[i + 1]) < options.min_turn_rad) {
        vertices.erase(vertices.begin() + i);
        changed = true;
        break;
      }
    }
  }

  // 2. Vertex nodes, clustered.
  TopologicalGraph graph;
  std::vector<int> vertex_node(vertices.size());  // index into graph.nodes
  for (size_t i = 0; i < vertices.size(); ++i) {
    const bool end = i == 0 || i + 1 == vertices.size() ||
                     TurnAngle(vertices[i - 1], vertices[i], vertices[i + 1]) > options.u_turn_rad;
    const TopoNodeKind kind = end ? TopoNodeKind::kCorridorEnd : TopoNodeKind::kIntersection;
    int found = -1;
    for (size_t n = 0; n < graph.nodes.size(); ++n) {
      if ((graph.nodes[n].position_m - vertices[i]).norm() <= options.merge_radius_m) {
        found = static_cast<int>(n);
        break;
      }
    }
    if (found == -1) {
      TopoNode node;
      node.id = static_cast<int64_t>(graph.nodes.size()) + 1;
      node.kind = kind;
      node.position_m = vertices[i];
      graph.nodes.push_back(node);
      found = static_cast<int>(graph.nodes.size()) - 1;
    } else if (kind == TopoNodeKind::kIntersection) {
      graph.nodes[found].kind = kind;
    }
    vertex_node[i] = found;
  }
  for (TopoNode& node : graph.nodes) {
    node.place_type =
        node.kind == TopoNodeKind::kIntersection ? PlaceType::kJunction : PlaceType::kCorridorEnd;
  }

  // Segments between the (clustered) vertex node positions.
  std::vector<std::pair<Vec, Vec>> segments;
  for (size_t i = 0; i + 1 < vertices.size(); ++i) {
    const Vec a = graph.nodes[vertex_node[i]].position_m;
    const Vec b = graph.nodes[vertex_node[i + 1]].position_m;
    if ((b - a).norm() > 1e-6) segments.push_back({a, b});
  }

  // 3. Door nodes on the nearest segment, ordered along the segments.
  std::vector<std::tuple<size_t, double, TopoNode>> door_nodes;
  for (const DoorSighting& door : doors) {
    double best = options.max_door_distance_m;
    int best_segment = -1;
    double best_t = 0.0;
    for (size_t s = 0; s < segments.size(); ++s) {
      const auto [d, t] = Project(door.position_m, segments[s].first, segments[s].second);
      if (d <= best) {
        best = d;
        best_segment = static_cast<int>(s);
        best_t = std::clamp(t, 0.0, 1.0);
      }
    }
    if (best_segment < 0) continue;
    TopoNode node;
    node.kind = TopoNodeKind::kDoor;
    node.place_type = PlaceType::kDoorArea;
    const auto& [a, b] = segments[best_segment];
    node.position_m = a + best_t * (b - a);
    node.landmark_id = door.landmark_id;
    node.label = door.label;
    door_nodes.emplace_back(best_segment, best_t, std::move(node));
  }
  std::stable_sort(door_nodes.begin(), door_nodes.end(), [](const auto& x, const auto& y) {
    return std::tie(std::get<0>(x), std::get<1>(x)) < std::tie(std::get<0>(y), std::get<1>(y));
  });
  for (auto& entry : door_nodes) {
    TopoNode& node = std::get<2>(entry);
    node.id = static_cast<int64_t>(graph.nodes.size()) + 1;
    graph.nodes.push_back(std::move(node));
  }

  // 4. Chain the nodes lying on each segment.
  std::map<std::pair<int64_t, int64_t>, double> edges;
  for (const auto& [a, b] : segments) {
    const double length = (b - a).norm();
    const double eps = options.on_segment_tolerance_m / length;
    std::vector<std::pair<double, int64_t>> on_segment;  // (t, node id)
    for (const TopoNode& node : graph.nodes) {
      const auto [d, t] = Project(node.position_m, a, b);
      if (d <= options.on_segment_tolerance_m && t >= -eps && t <= 1.0 + eps) {
        on_segment.push_back({t, node.id});
      }
    }
    std::sort(on_segment.begin(), on_segment.end());
    for (size_t k = 0; k + 1 < on_segment.size(); ++k) {
      const int64_t u = on_segment[k].second, v = on_segment[k + 1].second;
      const double d = (graph.nodes[u - 1].position_m - graph.nodes[v - 1].position_m).norm();
      const auto key = std::minmax(u, v);
      auto [it, inserted] = edges.emplace(key, d);
      if (!inserted) it->second = std::min(it->second, d);
    }
  }
  for (const auto& [key, length] : edges) graph.edges.push_back({key.first, key.second, length});

  // 5. Nearest keyframes per node.
  for (TopoNode& node : graph.nodes) {
    std::vector<std::pair<double, int64_t>> by_distance;
    for (const TrajectoryPoint& p : trajectory) {
      by_distance.push_back({(p.position_m - node.position_m).squaredNorm(), p.keyframe_id});
    }
    const size_t k = std::min<size_t>(options.keyframes_per_node, by_distance.size());
    std::partial_sort(by_distance.begin(), by_distance.begin() + k, by_distance.end());
    for (size_t i = 0; i < k; ++i) node.keyframe_ids.push_back(by_distance[i].second);
  }
  return graph;
}

}  // namespace signmap::semantic_map
