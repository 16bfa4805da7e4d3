// Exports of a semantic map to files other tools read (issue 4 "Exports and
// pictures"; `signmap map export`):
//
//   * map_server PGM + YAML of the occupancy grid (libs/datasets writer:
//     free 254, occupied 0, unknown 205; row 0 of the image is the top);
//   * GeoJSON of the landmarks and the topological graph, shaped so Nav2's
//     route server (nav2_route GeoJsonGraphFileLoader) can load the graph;
//   * the keyframe trajectory in TUM format (evo, TUM RGB-D tools);
//   * the map points as an ASCII PCD v0.7 point cloud (PCL, CloudCompare);
//   * a PNG picture: grid, trajectory, graph and every landmark with its text.
//
// Everything is in the map frame (REP-103, metres). The functions are pure
// apart from the Write* ones, which write one file (two for map_server) and
// return INVALID_ARGUMENT for unexportable data or INTERNAL/NOT_FOUND-style
// I/O errors naming the path. No exceptions escape (OpenCV's are caught).
//
// Thread safety: all functions are thread-compatible (no shared state).
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "libs/datasets/occupancy_map_io.h"
#include "libs/datasets/trajectory_io.h"
#include "libs/semantic_map/map_store.h"
#include "libs/semantic_map/map_types.h"

namespace signmap::semantic_map {

// Everything the exports need, read from a store at one moment (per layer:
// the store has no multi-call snapshot, so a map written meanwhile may mix
// layers of two moments).
struct MapSnapshot {
  MapInfo info;
  std::optional<OccupancyGrid> grid;    // nullopt when the map has no grid
  std::vector<TextLandmark> landmarks;  // ascending ids
  std::vector<Keyframe> keyframes;      // ascending stamp, then id (the trajectory)
  std::vector<MapPoint> points;         // ascending ids
  TopologicalGraph graph;
};

struct SnapshotOptions {
  int64_t grid_version = 0;  // 0 = the latest
  int page_size = 1000;      // items per List call
  bool load_points = true;   // map points can be millions; skip when not needed
};

// Reads every layer of `map_id`. Errors: the store's (NOT_FOUND for an
// unknown map or a missing grid_version ≠ 0).
absl::StatusOr<MapSnapshot> LoadMapSnapshot(MapStore* store, absl::string_view map_id,
                                            const SnapshotOptions& options = {});

// --- map_server -----------------------------------------------------------------
// The grid in libs/datasets' layout (same cell convention: row 0 = lowest y).
datasets::OccupancyGrid ToDatasetsGrid(const OccupancyGrid& grid);
// Writes `yaml_path` and the PGM beside it (same stem, ".pgm").
absl::Status WriteMapServerMap(const OccupancyGrid& grid, const std::string& yaml_path);

// --- GeoJSON ---------------------------------------------------------------------
// A FeatureCollection (RFC 7946 structure) whose coordinates are map-frame
// metres [x, y] (landmarks [x, y, z]) — not WGS84 longitude/latitude, so GIS
// tools must treat it as a local planar CRS. Foreign members at the top:
// "map_id", "frame" ("map"), "units" ("m").
//
// Features, each with properties.layer:
//   * "landmark": Point; properties id (see below), landmark_id, text, kind
//     ("room_number" | "name" | "other" | "unspecified"), observation_count,
//     mean_confidence, normal [nx, ny, nz] (zero = unknown).
//   * "node": Point; properties id (= the node id), frame, kind ("door" |
//     "intersection" | "corridor_end" | "unspecified"), place_type, label,
//     landmark_id, keyframe_ids.
//   * "edge": LineString [from, to]; properties id, startid, endid (Nav2's
//     names), from, to (the stored node ids, from < to), length_m.
//
// Nav2 route graph: nav2_route loads every Point as a node (properties.id,
// optional frame) and every LineString as a *directed* edge (id, startid,
// endid), and needs ids unique across nodes and edges. Hence: edges are
// written once per direction by default (`directed_edge_pairs`), edge ids
// start after the largest node id and landmark ids after the edges (the
// landmark's own id is landmark_id). Landmarks would become isolated route
// nodes, so export a route graph with include_landmarks = false
// (`signmap map export --format geojson --graph_only`).
struct GeoJsonOptions {
  bool include_landmarks = true;
  bool include_graph = true;
  // true: each undirected edge as two features (a→b, b→a) for Nav2;
  // false: one feature per stored edge (startid = from, endid = to).
  bool directed_edge_pairs = true;
  std::string frame_id = "map";  // properties.frame of the nodes
};

std::string ToGeoJson(const MapSnapshot& map, const GeoJsonOptions& options = {});
absl::Status WriteGeoJson(const MapSnapshot& map, const std::string& path,
                          const GeoJsonOptions& options = {});

// --- TUM trajectory --------------------------------------------------------------
// One pose per keyframe, T_map_camera at the keyframe's stamp [s since the
// Unix epoch], ordered by stamp then id.
std::vector<datasets::StampedPose3D> KeyframeTrajectory(const std::vector<Keyframe>& keyframes);
absl::Status WriteTumKeyframes(const std::vector<Keyframe>& keyframes, const std::string& path);

// --- PCD -------------------------------------------------------------------------
// ASCII PCD v0.7: FIELDS x y z, SIZE 4 4 4, TYPE F F F, COUNT 1 1 1,
// WIDTH = POINTS = n, HEIGHT 1 (unorganised), VIEWPOINT 0 0 0 1 0 0 0,
// DATA ascii; coordinates with float precision (9 significant digits).
std::string ToPcd(const std::vector<MapPoint>& points);
absl::Status WritePcd(const std::vector<MapPoint>& points, const std::string& path);

// --- PNG picture -----------------------------------------------------------------
// Layout, top to bottom: a title strip (header_height_px) naming the map and
// its layer counts; the map area; a legend strip (legend_height_px) with a
// scale bar, the axes and the symbols. The map area covers the bounding box
// of the grid, keyframes, landmarks and nodes plus margin_m on every side,
// at pixels_per_m, and is at least min_map_size_px in each direction; the
// picture is at least 760 px wide so that the legend fits (content centred). x grows to the right,
// y upwards (map frame seen from above).
//
// Grid in grey (free white, occupied near-black, unknown light grey); the
// trajectory as a blue polyline with its start marked; graph edges orange
// with their length, nodes as discs coloured by kind; every landmark as a
// dot coloured by kind with its text in a boxed label placed to avoid other
// labels (with a leader line when pushed away).
struct MapImageOptions {
  // Scale [px/m]; 0 = fit the longer side of the map area to target_size_px
  // (clamped to [5, 80] px/m so that cells stay visible and text legible).
  double pixels_per_m = 0.0;
  int target_size_px = 1600;
  int min_map_size_px = 400;
  double margin_m = 1.0;
  int header_height_px = 44;
  int legend_height_px = 64;
  int font_height_px = 16;  // landmark labels; titles are larger
  // TrueType font for UTF-8 labels; empty or unreadable = OpenCV's Hershey
  // font (ASCII only).
  std::string font_path = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
  // Refuse pictures larger than this (RESOURCE_EXHAUSTED) [pixels].
  int64_t max_pixels = 40'000'000;
};

// The size RenderMapImage will produce (width, height) [px].
cv::Size MapImageSize(const MapSnapshot& map, const MapImageOptions& options = {});
// A CV_8UC3 BGR picture. RESOURCE_EXHAUSTED above max_pixels;
// INVALID_ARGUMENT for bad options.
absl::StatusOr<cv::Mat> RenderMapImage(const MapSnapshot& map, const MapImageOptions& options = {});
absl::Status WriteMapPng(const MapSnapshot& map, const std::string& path,
                         const MapImageOptions& options = {});

}  // namespace signmap::semantic_map
