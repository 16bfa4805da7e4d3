#include "libs/semantic_map/topology.h"

#include <random>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace signmap::semantic_map {
namespace {

std::vector<TrajectoryPoint> Path(const std::vector<Eigen::Vector2d>& corners, double step_m,
                                  double wobble_m = 0.0) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> noise(-wobble_m, wobble_m);
  std::vector<TrajectoryPoint> path;
  for (size_t c = 0; c + 1 < corners.size(); ++c) {
    const Eigen::Vector2d d = corners[c + 1] - corners[c];
    const int steps = static_cast<int>(std::round(d.norm() / step_m));
    for (int i = (c == 0 ? 0 : 1); i <= steps; ++i) {
      Eigen::Vector2d p = corners[c] + d * (double(i) / steps);
      if (i > 0 && i < steps) p += Eigen::Vector2d(noise(rng), noise(rng));
      path.push_back({static_cast<int64_t>(path.size()) + 1, p});
    }
  }
  return path;
}

const TopoNode* NodeOf(const TopologicalGraph& g, int64_t id) {
  for (const TopoNode& n : g.nodes) {
    if (n.id == id) return &n;
  }
  return nullptr;
}

TEST(TopologyTest, StraightCorridorIsAChainOfDoors) {
  const auto path = Path({{0, 0}, {10, 0}}, 0.25, /*wobble_m=*/0.1);
  const std::vector<DoorSighting> doors = {
      {101, {2.0, 0.9}, "510"}, {102, {5.0, -0.9}, "512"}, {103, {8.0, 0.9}, "514"}};
  auto g = BuildTopologicalGraph(path, doors);
  ASSERT_TRUE(g.ok()) << g.status();
  ASSERT_EQ(g->nodes.size(), 5u);
  ASSERT_EQ(g->edges.size(), 4u);
  // Walk the chain from the start node.
  int ends = 0, door_nodes = 0;
  for (const TopoNode& n : g->nodes) {
    ends += n.kind == TopoNodeKind::kCorridorEnd;
    door_nodes += n.kind == TopoNodeKind::kDoor;
    EXPECT_EQ(n.keyframe_ids.size(), 3u);
  }
  EXPECT_EQ(ends, 2);
  EXPECT_EQ(door_nodes, 3);
  std::vector<std::string> labels;
  std::vector<double> lengths;
  int64_t at = 1, previous = 0;
  for (int hop = 0; hop < 4; ++hop) {
    for (const TopoEdge& e : g->edges) {
      const int64_t other = e.from_node_id == at ? e.to_node_id
                            : e.to_node_id == at ? e.from_node_id
                                                 : 0;
      if (other != 0 && other != previous) {
        lengths.push_back(e.length_m);
        previous = at;
        at = other;
        labels.push_back(NodeOf(*g, at)->label);
        break;
      }
    }
  }
  EXPECT_THAT(labels, ::testing::ElementsAre("510", "512", "514", ""));
  ASSERT_EQ(lengths.size(), 4u);
  EXPECT_NEAR(lengths[0], 2.0, 0.1);
  EXPECT_NEAR(lengths[1], 3.0, 0.1);
  EXPECT_NEAR(lengths[2], 3.0, 0.1);
  EXPECT_NEAR(lengths[3], 2.0, 0.1);
  EXPECT_EQ(NodeOf(*g, 4)->landmark_id, 102);  // ids: 1, 2 ends, then doors
}

TEST(TopologyTest, TurnsBecomeIntersectionsAndUTurnsEnds) {
  // Drive east, turn north at (10, 0), drive to (10, 6), come back to the
  // corner and continue east to (16, 0).
  const auto path = Path({{0, 0}, {10, 0}, {10, 6}, {10, 0}, {16, 0}}, 0.25);
  auto g = BuildTopologicalGraph(path, {{7, {10.9, 3.0}, "Lab"}});
  ASSERT_TRUE(g.ok()) << g.status();
  int intersections = 0, ends = 0;
  for (const TopoNode& n : g->nodes) {
    intersections += n.kind == TopoNodeKind::kIntersection;
    ends += n.kind == TopoNodeKind::kCorridorEnd;
  }
  EXPECT_EQ(intersections, 1);  // (10, 0), visited twice, one node
  EXPECT_EQ(ends, 3);           // start, the dead end at (10, 6), the finish
  EXPECT_EQ(g->nodes.size(), 5u);
  // Edges: start–corner 10 m, corner–door 3, door–dead end 3, corner–finish 6.
  double total = 0.0;
  for (const TopoEdge& e : g->edges) total += e.length_m;
  EXPECT_EQ(g->edges.size(), 4u);
  EXPECT_NEAR(total, 22.0, 1e-6);
}

TEST(TopologyTest, Errors) {
  EXPECT_EQ(BuildTopologicalGraph({{1, {0, 0}}, {2, {0, 0}}}, {}).status().code(),
            absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(BuildTopologicalGraph({{1, {0, 0}}, {2, {std::nan(""), 0}}}, {}).status().code(),
            absl::StatusCode::kInvalidArgument);
  TopologyOptions bad;
  bad.merge_radius_m = -1;
  EXPECT_EQ(BuildTopologicalGraph({{1, {0, 0}}, {2, {1, 0}}}, {}, bad).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace signmap::semantic_map
