#include "libs/datasets/g2o_io.h"

#include "libs/datasets/test_util.h"

namespace signmap::datasets {
namespace {

using ::signmap::datasets::testing::IsOkAndHolds;
using ::signmap::datasets::testing::StatusIs;
using ::signmap::datasets::testing::TempDir;
using ::testing::ElementsAre;
using ::testing::Field;
using ::testing::SizeIs;

constexpr char kGraph[] =
    "# a triangle\n"
    "VERTEX_SE2 0 0 0 0\n"
    "VERTEX_SE2 1 1.0 0.0 1.5707963\n"
    "VERTEX_SE2 2 1.0 1.0 3.5\n"  // normalised to 3.5 - 2 pi
    "EDGE_SE2 0 1 1 0 1.5707963 11.1 -0.25 0 400 0 2496.8\n"
    "EDGE_SE2 1 2 1 0 1.5 100 0 0 100 0 1000\n"
    "FIX 0\n";

TEST(G2oTest, ReadsVerticesEdgesAndFix) {
  TempDir tmp;
  const auto graph = ReadG2oPoseGraph2D(tmp.Write("g.g2o", kGraph));
  ASSERT_TRUE(graph.ok()) << graph.status();
  ASSERT_THAT(graph->vertices, SizeIs(3));
  ASSERT_THAT(graph->edges, SizeIs(2));
  EXPECT_THAT(graph->fixed, ElementsAre(0));
  EXPECT_NEAR(graph->vertices[2].pose_world_node.yaw_rad, 3.5 - 2 * M_PI, 1e-12);
  const auto& e = graph->edges[0];
  EXPECT_EQ(e.from, 0);
  EXPECT_EQ(e.to, 1);
  EXPECT_DOUBLE_EQ(e.information(0, 0), 11.1);
  EXPECT_DOUBLE_EQ(e.information(0, 1), -0.25);
  EXPECT_DOUBLE_EQ(e.information(1, 0), -0.25);  // symmetric
  EXPECT_DOUBLE_EQ(e.information(1, 1), 400);
  EXPECT_DOUBLE_EQ(e.information(2, 2), 2496.8);
}

TEST(G2oTest, WriteThenReadIsLossless) {
  TempDir tmp;
  const auto graph = ParseG2oPoseGraph2D(kGraph, "g");
  ASSERT_TRUE(graph.ok()) << graph.status();
  ASSERT_TRUE(WriteG2oPoseGraph2D(tmp.Path("out.g2o"), *graph).ok());
  const auto back = ReadG2oPoseGraph2D(tmp.Path("out.g2o"));
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_THAT(back->vertices, SizeIs(3));
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back->vertices[i].id, graph->vertices[i].id);
    EXPECT_EQ(back->vertices[i].pose_world_node.yaw_rad,
              graph->vertices[i].pose_world_node.yaw_rad);
  }
  EXPECT_EQ(back->edges[0].information, graph->edges[0].information);
  EXPECT_EQ(back->edges[1].measurement_from_to.x_m, 1.0);
  EXPECT_EQ(back->fixed, graph->fixed);
}

TEST(G2oTest, MalformedInputNamesFileLineAndField) {
  TempDir tmp;
  EXPECT_THAT(
      ReadG2oPoseGraph2D(tmp.Write("a.g2o", "VERTEX_SE2 0 0 0\n")),
      StatusIs(absl::StatusCode::kInvalidArgument, "a.g2o:1: VERTEX_SE2: expected 5 fields"));
  EXPECT_THAT(ReadG2oPoseGraph2D(tmp.Write("b.g2o", "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 0 1 1 1\n")),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "b.g2o:2: id: duplicate vertex 0 (first on line 1)"));
  EXPECT_THAT(
      ReadG2oPoseGraph2D(
          tmp.Write("c.g2o", "VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 7 1 0 0 1 0 0 1 0 1\n")),
      StatusIs(absl::StatusCode::kInvalidArgument, "c.g2o:2: EDGE_SE2: vertex 7 is not defined"));
  EXPECT_THAT(ReadG2oPoseGraph2D(tmp.Write("d.g2o",
                                           "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 0 0 0\n"
                                           "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 nan\n")),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "d.g2o:3: I33: expected a finite number, got 'nan'"));
  EXPECT_THAT(
      ReadG2oPoseGraph2D(tmp.Write("e.g2o",
                                   "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 0 0 0\n"
                                   "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 -5\n")),
      StatusIs(absl::StatusCode::kInvalidArgument, "e.g2o:3: information: not positive definite"));
  EXPECT_THAT(
      ReadG2oPoseGraph2D(tmp.Write("f.g2o", "VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 1\n")),
      StatusIs(absl::StatusCode::kInvalidArgument, "f.g2o:2: EDGE_SE2: expected 12 fields"));
  EXPECT_THAT(
      ReadG2oPoseGraph2D(tmp.Write("g.g2o", "VERTEX_XY 3 1 2\n")),
      StatusIs(absl::StatusCode::kInvalidArgument, "g.g2o:1: unsupported element 'VERTEX_XY'"));
  G2oReadOptions lenient;
  lenient.skip_unknown_elements = true;
  EXPECT_THAT(ReadG2oPoseGraph2D(tmp.Path("g.g2o"), lenient),
              IsOkAndHolds(Field(&PoseGraph2D::vertices, SizeIs(0))));
  EXPECT_THAT(
      ReadG2oPoseGraph2D(tmp.Write("h.g2o", "FIX 4\n")),
      StatusIs(absl::StatusCode::kInvalidArgument, "h.g2o:1: FIX: vertex 4 is not defined"));
  EXPECT_THAT(ReadG2oPoseGraph2D(tmp.Write("i.g2o", "VERTEX_SE2 1.5 0 0 0\n")),
              StatusIs(absl::StatusCode::kInvalidArgument, "i.g2o:1: id: expected an integer"));
}

TEST(PoseGraphs2dTest, ReadsIntelAndMit) {
  SIGNMAP_REQUIRE_SHARED_DATA(dir, "pose_graphs_2d");
  const auto intel = ReadG2oPoseGraph2D(dir + "/INTEL.g2o");
  ASSERT_TRUE(intel.ok()) << intel.status();
  EXPECT_THAT(intel->vertices, SizeIs(1228));  // README: 1228 poses, 1483 edges
  EXPECT_THAT(intel->edges, SizeIs(1483));
  EXPECT_DOUBLE_EQ(intel->vertices[1].pose_world_node.yaw_rad, -0.000642);
  EXPECT_DOUBLE_EQ(intel->edges[2].measurement_from_to.x_m, 0.011003);
  EXPECT_DOUBLE_EQ(intel->edges[2].information(0, 1), 69216.359995);
  const auto mit = ReadG2oPoseGraph2D(dir + "/MIT.g2o");
  ASSERT_TRUE(mit.ok()) << mit.status();
  EXPECT_THAT(mit->vertices, SizeIs(808));
  EXPECT_THAT(mit->edges, SizeIs(827));
}

}  // namespace
}  // namespace signmap::datasets
