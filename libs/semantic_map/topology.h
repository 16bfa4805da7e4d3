// Builds the topological graph of a map from the robot's trajectory and the
// door landmarks along it (paper 000 §3.3: nodes are doors and
// intersections, edges are passable routes with lengths; a straight
// corridor is a chain of door nodes).
//
// Method:
//  1. The trajectory (keyframe positions in capture order) is simplified with
//     Douglas–Peucker (simplify_tolerance_m); vertices turning less than
//     min_turn_rad are dropped, so a corridor driven with wobble stays one
//     segment.
//  2. Vertex nodes: the first and last vertex and every remaining turn.
//     A turn sharper than u_turn_rad (the robot came back) or an end of the
//     trajectory is a CORRIDOR_END, other turns are INTERSECTIONs. Vertices
//     within merge_radius_m of an existing vertex node are that node (the
//     robot passed the same junction twice); INTERSECTION wins over
//     CORRIDOR_END.
//  3. Door nodes: each door is projected onto the nearest segment when it is
//     at most max_door_distance_m away (the node sits on the path in front of
//     the door); farther doors are left out.
//  4. Edges: along each segment, the nodes lying on it (within
//     on_segment_tolerance_m) are sorted and chained; the edge length is the
//     distance between consecutive nodes. A segment driven twice gives the
//     same edges, which are kept once.
//  5. Every node gets the keyframes_per_node nearest keyframes.
//
// Limitations: only places the robot drove through become nodes, and a
// junction crossed straight on is not detected (the laser place classifier
// of paper 000 §3.1 would add it). Coordinates are 2D (x, y) in the map frame.
//
// Thread safety: pure.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/semantic_map/map_types.h"

namespace signmap::semantic_map {

struct TopologyOptions {
  // Douglas–Peucker tolerance [m]: lateral wobble below this is ignored.
  // 0.5 m is about a quarter of a hotel corridor's width (1.85 m, paper 000).
  double simplify_tolerance_m = 0.5;
  // Turns below this [rad] are not junctions (30°).
  double min_turn_rad = 0.5235987755982988;
  // Turns above this [rad] are the robot coming back: a corridor end (150°).
  double u_turn_rad = 2.6179938779914944;
  // Vertex nodes closer than this [m] are one node.
  double merge_radius_m = 1.5;
  // Doors farther than this from the path [m] get no node.
  double max_door_distance_m = 3.0;
  // A node within this lateral distance [m] of a segment lies on it.
  double on_segment_tolerance_m = 0.5;
  // Keyframes attached to each node (paper 000: three).
  int keyframes_per_node = 3;

  // INVALID_ARGUMENT naming the first field out of range.
  absl::Status Validate() const;
};

struct TrajectoryPoint {
  int64_t keyframe_id = 0;
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();  // map frame [m]
};

struct DoorSighting {
  int64_t landmark_id = 0;
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();  // the doorplate, map frame [m]
  std::string label;                                     // its text
};

// Builds the graph; node ids are 1.. in creation order (vertex nodes along
// the trajectory, then doors along the segments). build_time is left at the
// epoch for the caller to set. Errors: INVALID_ARGUMENT (options, non-finite
// positions), FAILED_PRECONDITION when the trajectory has fewer than two
// distinct positions.
absl::StatusOr<TopologicalGraph> BuildTopologicalGraph(
    const std::vector<TrajectoryPoint>& trajectory, const std::vector<DoorSighting>& doors,
    const TopologyOptions& options = {});

}  // namespace signmap::semantic_map
