// 2D pose graphs in g2o's text format (the INTEL / MIT benchmark graphs):
//
//   VERTEX_SE2 id x y theta
//   EDGE_SE2   from to dx dy dtheta I11 I12 I13 I22 I23 I33
//   FIX        id [id …]
//
// A vertex is the pose T_world_node [m, m, rad]. An edge measures the pose of
// node `to` in the frame of node `from` (T_from_to), with the 3x3 information
// matrix (inverse covariance, order x y theta) given by its upper triangle
// row by row. Angles are normalised to (-pi, pi] on reading. '#' starts a
// comment line. Other element types (VERTEX_XY, EDGE_SE2_XY, …) are an error
// unless skipped explicitly, since silently dropping landmarks would change
// the problem being solved.
#pragma once

#include <Eigen/Core>
#include <set>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/common/sensor_types.h"

namespace signmap::datasets {

struct PoseGraph2D {
  struct Vertex {
    int id = 0;
    Pose2D pose_world_node;  // initial guess as stored in the file
  };
  struct Edge {
    int from = 0;
    int to = 0;
    Pose2D measurement_from_to;                                 // T_from_to
    Eigen::Matrix3d information = Eigen::Matrix3d::Identity();  // symmetric, x y theta
  };
  std::vector<Vertex> vertices;  // file order; ids unique
  std::vector<Edge> edges;       // file order; both ends are vertex ids
  std::set<int> fixed;           // ids named on FIX lines
};

struct G2oReadOptions {
  // Skip element types other than VERTEX_SE2 / EDGE_SE2 / FIX instead of
  // failing on them.
  bool skip_unknown_elements = false;
  // Require every information matrix to be positive definite (an optimizer
  // divides by it; a zero or negative entry is usually a column mix-up).
  bool require_positive_definite_information = true;
};

// Reads a g2o file. Errors: NOT_FOUND; INVALID_ARGUMENT "<file>:<line>:
// <field>: …" for a wrong field count, a non-number or non-finite value, a
// duplicate vertex id, an edge or FIX naming an unknown vertex, a
// non-positive-definite information matrix, or an unknown element type.
absl::StatusOr<PoseGraph2D> ReadG2oPoseGraph2D(const std::string& path,
                                               const G2oReadOptions& options = {});

// Parses g2o text; `name` is used in error messages as the file.
absl::StatusOr<PoseGraph2D> ParseG2oPoseGraph2D(const std::string& content, const std::string& name,
                                                const G2oReadOptions& options = {});

// Writes vertices, edges and a FIX line (if any). INVALID_ARGUMENT for
// non-finite values or edges naming unknown vertices.
absl::Status WriteG2oPoseGraph2D(const std::string& path, const PoseGraph2D& graph);

}  // namespace signmap::datasets
