// Map snapshot, map_server, GeoJSON, TUM and PCD exports (the PNG picture is
// in map_render.cc).
#include "libs/semantic_map/exports.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "libs/common/status_macros.h"

namespace signmap::semantic_map {
namespace {

// Pages through a List call until the last page.
template <typename T, typename ListFn>
absl::StatusOr<std::vector<T>> ListAll(int page_size, ListFn list) {
  std::vector<T> all;
  PageRequest page{page_size, ""};
  while (true) {
    ASSIGN_OR_RETURN(Page<T> result, list(page));
    for (T& item : result.items) all.push_back(std::move(item));
    if (result.next_page_token.empty()) return all;
    page.page_token = result.next_page_token;
  }
}

absl::Status WriteFile(const std::string& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return absl::PermissionDeniedError(absl::StrCat("cannot write ", path));
  out << content;
  out.close();
  if (!out) return absl::InternalError(absl::StrCat("write failed: ", path));
  return absl::OkStatus();
}

// The shortest of %.15g / %.17g that reads back to the same double (JSON
// has no NaN/Inf: those become null, which validation keeps out anyway).
std::string Num(double v) {
  if (!std::isfinite(v)) return "null";
  std::string s = absl::StrFormat("%.15g", v);
  if (std::strtod(s.c_str(), nullptr) != v) s = absl::StrFormat("%.17g", v);
  return s;
}

std::string JsonString(absl::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += absl::StrFormat("\\u%04x", static_cast<int>(c));
        } else {
          out += c;  // UTF-8 passes through
        }
    }
  }
  return out + "\"";
}

std::string JsonIds(const std::vector<int64_t>& ids) {
  std::string out = "[";
  for (size_t i = 0; i < ids.size(); ++i) absl::StrAppend(&out, i ? ", " : "", ids[i]);
  return out + "]";
}

absl::string_view NodeKindName(TopoNodeKind kind) {
  switch (kind) {
    case TopoNodeKind::kDoor:
      return "door";
    case TopoNodeKind::kIntersection:
      return "intersection";
    case TopoNodeKind::kCorridorEnd:
      return "corridor_end";
    default:
      return "unspecified";
  }
}

absl::string_view PlaceTypeName(PlaceType type) {
  switch (type) {
    case PlaceType::kCorridor:
      return "corridor";
    case PlaceType::kDoorArea:
      return "door_area";
    case PlaceType::kCorridorEnd:
      return "corridor_end";
    case PlaceType::kJunction:
      return "junction";
    case PlaceType::kOpenArea:
      return "open_area";
    default:
      return "unspecified";
  }
}

}  // namespace

absl::StatusOr<MapSnapshot> LoadMapSnapshot(MapStore* store, absl::string_view map_id,
                                            const SnapshotOptions& options) {
  MapSnapshot snap;
  const int size = std::max(1, options.page_size);
  ASSIGN_OR_RETURN(snap.info, store->GetMap(map_id));
  absl::StatusOr<OccupancyGrid> grid = store->GetOccupancyGrid(map_id, options.grid_version);
  if (grid.ok()) {
    snap.grid = std::move(*grid);
  } else if (!(absl::IsNotFound(grid.status()) && options.grid_version == 0)) {
    return grid.status();
  }
  ASSIGN_OR_RETURN(snap.landmarks, ListAll<TextLandmark>(size, [&](const PageRequest& p) {
                     return store->ListTextLandmarks(map_id, p);
                   }));
  ASSIGN_OR_RETURN(snap.keyframes, ListAll<Keyframe>(size, [&](const PageRequest& p) {
                     return store->ListKeyframes(map_id, p);
                   }));
  std::stable_sort(snap.keyframes.begin(), snap.keyframes.end(),
                   [](const Keyframe& a, const Keyframe& b) {
                     return a.stamp != b.stamp ? a.stamp < b.stamp : a.id < b.id;
                   });
  if (options.load_points) {
    ASSIGN_OR_RETURN(snap.points, ListAll<MapPoint>(size, [&](const PageRequest& p) {
                       return store->ListMapPoints(map_id, p);
                     }));
  }
  ASSIGN_OR_RETURN(snap.graph, store->GetTopologicalGraph(map_id));
  return snap;
}

datasets::OccupancyGrid ToDatasetsGrid(const OccupancyGrid& grid) {
  datasets::OccupancyGrid out;
  out.width = grid.width;
  out.height = grid.height;
  out.resolution_m = grid.resolution_m;
  out.origin = grid.origin;
  out.cells = grid.cells;
  return out;
}

absl::Status WriteMapServerMap(const OccupancyGrid& grid, const std::string& yaml_path) {
  return datasets::WriteMapServerMap(ToDatasetsGrid(grid), yaml_path);
}

std::string ToGeoJson(const MapSnapshot& map, const GeoJsonOptions& options) {
  std::vector<std::string> features;
  int64_t next_id = 1;
  for (const TopoNode& n : map.graph.nodes) next_id = std::max(next_id, n.id + 1);
  if (options.include_graph) {
    for (const TopoNode& n : map.graph.nodes) {
      features.push_back(absl::StrCat(
          R"({"type": "Feature", "geometry": {"type": "Point", "coordinates": [)",
          Num(n.position_m.x()), ", ", Num(n.position_m.y()),
          R"(]}, "properties": {"layer": "node", "id": )", n.id, ", \"frame\": ",
          JsonString(options.frame_id), ", \"kind\": ", JsonString(NodeKindName(n.kind)),
          ", \"place_type\": ", JsonString(PlaceTypeName(n.place_type)),
          ", \"label\": ", JsonString(n.label), ", \"landmark_id\": ", n.landmark_id,
          ", \"keyframe_ids\": ", JsonIds(n.keyframe_ids), "}}"));
    }
    const auto position = [&](int64_t id) -> const TopoNode* {
      for (const TopoNode& n : map.graph.nodes) {
        if (n.id == id) return &n;
      }
      return nullptr;
    };
    for (const TopoEdge& e : map.graph.edges) {
      const TopoNode* a = position(e.from_node_id);
      const TopoNode* b = position(e.to_node_id);
      if (a == nullptr || b == nullptr) continue;  // dangling edge: not drawable
      for (int direction = 0; direction < (options.directed_edge_pairs ? 2 : 1); ++direction) {
        const TopoNode* start = direction == 0 ? a : b;
        const TopoNode* end = direction == 0 ? b : a;
        features.push_back(absl::StrCat(
            R"({"type": "Feature", "geometry": {"type": "LineString", "coordinates": [[)",
            Num(start->position_m.x()), ", ", Num(start->position_m.y()), "], [",
            Num(end->position_m.x()), ", ", Num(end->position_m.y()),
            R"(]]}, "properties": {"layer": "edge", "id": )", next_id++,
            ", \"startid\": ", start->id, ", \"endid\": ", end->id, ", \"from\": ", e.from_node_id,
            ", \"to\": ", e.to_node_id, ", \"length_m\": ", Num(e.length_m), "}}"));
      }
    }
  }
  if (options.include_landmarks) {
    for (const TextLandmark& l : map.landmarks) {
      features.push_back(absl::StrCat(
          R"({"type": "Feature", "geometry": {"type": "Point", "coordinates": [)",
          Num(l.position_m.x()), ", ", Num(l.position_m.y()), ", ", Num(l.position_m.z()),
          R"(]}, "properties": {"layer": "landmark", "id": )", next_id++,
          ", \"landmark_id\": ", l.id, ", \"text\": ", JsonString(l.text), ", \"kind\": ",
          JsonString(LandmarkKindName(l.kind)), ", \"observation_count\": ", l.observation_count,
          ", \"mean_confidence\": ", Num(l.MeanConfidence()), ", \"normal\": [", Num(l.normal.x()),
          ", ", Num(l.normal.y()), ", ", Num(l.normal.z()), "]}}"));
    }
  }
  std::string out = absl::StrCat(
      "{\"type\": \"FeatureCollection\", \"map_id\": ", JsonString(map.info.map_id),
      ", \"frame\": ", JsonString(options.frame_id), ", \"units\": \"m\",\n\"features\": [\n");
  for (size_t i = 0; i < features.size(); ++i) {
    absl::StrAppend(&out, features[i], i + 1 < features.size() ? ",\n" : "\n");
  }
  return out + "]}\n";
}

absl::Status WriteGeoJson(const MapSnapshot& map, const std::string& path,
                          const GeoJsonOptions& options) {
  return WriteFile(path, ToGeoJson(map, options));
}

std::vector<datasets::StampedPose3D> KeyframeTrajectory(const std::vector<Keyframe>& keyframes) {
  std::vector<const Keyframe*> sorted;
  for (const Keyframe& k : keyframes) sorted.push_back(&k);
  std::stable_sort(sorted.begin(), sorted.end(), [](const Keyframe* a, const Keyframe* b) {
    return a->stamp != b->stamp ? a->stamp < b->stamp : a->id < b->id;
  });
  std::vector<datasets::StampedPose3D> poses;
  for (const Keyframe* k : sorted) {
    datasets::StampedPose3D& p = poses.emplace_back();
    p.stamp_s = absl::ToDoubleSeconds(k->stamp - absl::UnixEpoch());
    p.position_m = k->pose.position_m;
    p.orientation = k->pose.orientation;
  }
  return poses;
}

absl::Status WriteTumKeyframes(const std::vector<Keyframe>& keyframes, const std::string& path) {
  return datasets::WriteTumTrajectory(path, KeyframeTrajectory(keyframes));
}

std::string ToPcd(const std::vector<MapPoint>& points) {
  std::string out = absl::StrCat(
      "# .PCD v0.7 - Point Cloud Data file format\n"
      "VERSION 0.7\n"
      "FIELDS x y z\n"
      "SIZE 4 4 4\n"
      "TYPE F F F\n"
      "COUNT 1 1 1\n"
      "WIDTH ",
      points.size(),
      "\nHEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\n"
      "POINTS ",
      points.size(), "\nDATA ascii\n");
  for (const MapPoint& p : points) {
    absl::StrAppendFormat(&out, "%.9g %.9g %.9g\n", static_cast<float>(p.position_m.x()),
                          static_cast<float>(p.position_m.y()),
                          static_cast<float>(p.position_m.z()));
  }
  return out;
}

absl::Status WritePcd(const std::vector<MapPoint>& points, const std::string& path) {
  for (const MapPoint& p : points) {
    if (!p.position_m.allFinite()) {
      return absl::InvalidArgumentError(absl::StrCat("map point ", p.id, ": not finite"));
    }
  }
  return WriteFile(path, ToPcd(points));
}

}  // namespace signmap::semantic_map
