#include "libs/datasets/g2o_io.h"

#include <Eigen/Cholesky>
#include <map>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/datasets/text_io.h"

namespace signmap::datasets {
namespace {

constexpr const char* kInfoFields[6] = {"I11", "I12", "I13", "I22", "I23", "I33"};

absl::StatusOr<std::vector<double>> ParseNumbers(const std::vector<absl::string_view>& f,
                                                 size_t first,
                                                 const std::vector<const char*>& names,
                                                 const std::string& file, int line) {
  std::vector<double> values(names.size());
  for (size_t i = 0; i < names.size(); ++i) {
    ASSIGN_OR_RETURN(values[i], ParseFiniteDouble(f[first + i], file, line, names[i]));
  }
  return values;
}

}  // namespace

absl::StatusOr<PoseGraph2D> ParseG2oPoseGraph2D(const std::string& content, const std::string& name,
                                                const G2oReadOptions& options) {
  PoseGraph2D graph;
  std::map<int, int> vertex_line;  // id → line of its VERTEX_SE2
  std::vector<int> edge_lines;
  std::vector<std::pair<int, int>> fix_ids;  // id, line
  for (const TextLine& line : SplitLines(content)) {
    const auto f = SplitWhitespace(line.text);
    if (f.empty() || f.front().front() == '#') continue;
    const absl::string_view tag = f.front();
    if (tag == "VERTEX_SE2") {
      if (f.size() != 5) {
        return ParseError(
            name, line.number, "VERTEX_SE2",
            absl::StrCat("expected 5 fields (VERTEX_SE2 id x y theta), got ", f.size()));
      }
      PoseGraph2D::Vertex v;
      ASSIGN_OR_RETURN(v.id, ParseInt(f[1], name, line.number, "id"));
      ASSIGN_OR_RETURN(const auto xyt, ParseNumbers(f, 2, {"x", "y", "theta"}, name, line.number));
      v.pose_world_node = {xyt[0], xyt[1], WrapAngleRad(xyt[2])};
      const auto [it, inserted] = vertex_line.emplace(v.id, line.number);
      if (!inserted) {
        return ParseError(
            name, line.number, "id",
            absl::StrCat("duplicate vertex ", v.id, " (first on line ", it->second, ")"));
      }
      graph.vertices.push_back(v);
    } else if (tag == "EDGE_SE2") {
      if (f.size() != 12) {
        return ParseError(name, line.number, "EDGE_SE2",
                          absl::StrCat("expected 12 fields (EDGE_SE2 from to dx dy dtheta I11 I12 "
                                       "I13 I22 I23 I33), got ",
                                       f.size()));
      }
      PoseGraph2D::Edge e;
      ASSIGN_OR_RETURN(e.from, ParseInt(f[1], name, line.number, "from"));
      ASSIGN_OR_RETURN(e.to, ParseInt(f[2], name, line.number, "to"));
      ASSIGN_OR_RETURN(const auto d, ParseNumbers(f, 3, {"dx", "dy", "dtheta"}, name, line.number));
      e.measurement_from_to = {d[0], d[1], WrapAngleRad(d[2])};
      ASSIGN_OR_RETURN(const auto I,
                       ParseNumbers(f, 6, {kInfoFields, kInfoFields + 6}, name, line.number));
      e.information << I[0], I[1], I[2],  //
          I[1], I[3], I[4],               //
          I[2], I[4], I[5];
      if (options.require_positive_definite_information &&
          e.information.llt().info() != Eigen::Success) {
        return ParseError(name, line.number, "information",
                          "not positive definite (I11 I12 I13 I22 I23 I33 is the upper triangle)");
      }
      graph.edges.push_back(e);
      edge_lines.push_back(line.number);
    } else if (tag == "FIX") {
      if (f.size() < 2) return ParseError(name, line.number, "FIX", "expected at least one id");
      for (size_t i = 1; i < f.size(); ++i) {
        ASSIGN_OR_RETURN(const int id, ParseInt(f[i], name, line.number, "id"));
        fix_ids.emplace_back(id, line.number);
      }
    } else if (!options.skip_unknown_elements) {
      return ParseError(name, line.number, "",
                        absl::StrCat("unsupported element '", tag.substr(0, 40),
                                     "' (only VERTEX_SE2, EDGE_SE2, FIX)"));
    }
  }
  // Vertices may follow the edges that use them, so ends are checked last.
  for (size_t i = 0; i < graph.edges.size(); ++i) {
    for (const int id : {graph.edges[i].from, graph.edges[i].to}) {
      if (!vertex_line.count(id)) {
        return ParseError(name, edge_lines[i], "EDGE_SE2",
                          absl::StrCat("vertex ", id, " is not defined"));
      }
    }
  }
  for (const auto& [id, line] : fix_ids) {
    if (!vertex_line.count(id)) {
      return ParseError(name, line, "FIX", absl::StrCat("vertex ", id, " is not defined"));
    }
    graph.fixed.insert(id);
  }
  return graph;
}

absl::StatusOr<PoseGraph2D> ReadG2oPoseGraph2D(const std::string& path,
                                               const G2oReadOptions& options) {
  ASSIGN_OR_RETURN(const std::string content, ReadFileToString(path));
  return ParseG2oPoseGraph2D(content, path, options);
}

absl::Status WriteG2oPoseGraph2D(const std::string& path, const PoseGraph2D& graph) {
  std::string out;
  std::set<int> ids;
  for (const auto& v : graph.vertices) {
    const Pose2D& p = v.pose_world_node;
    if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.yaw_rad)) {
      return absl::InvalidArgumentError(absl::StrCat(path, ": vertex ", v.id, " is not finite"));
    }
    ids.insert(v.id);
    absl::StrAppend(&out, "VERTEX_SE2 ", v.id, " ", FormatDouble(p.x_m), " ", FormatDouble(p.y_m),
                    " ", FormatDouble(p.yaw_rad), "\n");
  }
  for (const auto& e : graph.edges) {
    const Pose2D& m = e.measurement_from_to;
    if (!ids.count(e.from) || !ids.count(e.to)) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": edge ", e.from, "-", e.to, " names an unknown vertex"));
    }
    if (!std::isfinite(m.x_m) || !std::isfinite(m.y_m) || !std::isfinite(m.yaw_rad) ||
        !e.information.allFinite()) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": edge ", e.from, "-", e.to, " is not finite"));
    }
    absl::StrAppend(&out, "EDGE_SE2 ", e.from, " ", e.to, " ", FormatDouble(m.x_m), " ",
                    FormatDouble(m.y_m), " ", FormatDouble(m.yaw_rad));
    const Eigen::Matrix3d& I = e.information;
    for (const double v : {I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2)}) {
      absl::StrAppend(&out, " ", FormatDouble(v));
    }
    out += '\n';
  }
  if (!graph.fixed.empty()) {
    out += "FIX";
    for (const int id : graph.fixed) absl::StrAppend(&out, " ", id);
    out += '\n';
  }
  return WriteStringToFile(path, out);
}

}  // namespace signmap::datasets
