// ROS map_server maps: a YAML file describing an image (PGM, or any format
// OpenCV decodes) that holds an occupancy grid
// (http://wiki.ros.org/map_server#YAML_format):
//
//   image: willow.pgm          # relative to the YAML's folder, or absolute
//   resolution: 0.05           # [m / cell]
//   origin: [x, y, yaw]        # pose of the lower-left pixel in the map frame [m, m, rad]
//   negate: 0                  # 1: white is occupied
//   occupied_thresh: 0.65      # p(occupied) above this → 100
//   free_thresh: 0.196         # p(occupied) below this → 0
//   mode: trinary              # optional: trinary (default), scale, raw
//
// Pixel → cell (map_server's image_loader): p = (255 - mean of colour
// channels) / 255 (after `negate`); p > occupied_thresh → 100, p <
// free_thresh → 0, otherwise -1 (trinary) or 1 + 98 (p - free) / (occ - free)
// (scale); raw copies the byte. The image's row 0 is the top of the map;
// the grid's row 0 is the bottom (nav_msgs/OccupancyGrid convention).
// The writer follows map_saver: free → 254, occupied → 0, unknown → 205,
// with a YAML of negate 0, occupied_thresh 0.65, free_thresh 0.196, so
// write → read reproduces every -1 / 0 / 100 cell.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/common/sensor_types.h"

namespace signmap::datasets {

// An occupancy grid as nav_msgs/OccupancyGrid: cell (col, row) covers
// [origin + col * res, origin + (col + 1) * res) along the origin's x axis
// and likewise for rows along its y axis; row 0 is the lowest y.
struct OccupancyGrid {
  static constexpr int8_t kUnknown = -1;
  static constexpr int8_t kFree = 0;
  static constexpr int8_t kOccupied = 100;

  int width = 0;              // cells along x
  int height = 0;             // cells along y
  double resolution_m = 0.0;  // cell edge [m]
  Pose2D origin;              // map-frame pose of the lower-left corner of cell (0, 0)
  // width * height values, index = row * width + col; -1 unknown, 0..100
  // occupancy probability in percent. Empty only for a default-constructed grid.
  std::vector<int8_t> cells;

  int8_t At(int col, int row) const { return cells[static_cast<size_t>(row) * width + col]; }
};

// The map_server YAML fields.
struct MapServerYaml {
  enum class Mode { kTrinary, kScale, kRaw };
  std::string image_path;  // resolved against the YAML's folder
  double resolution_m = 0.0;
  Pose2D origin;
  bool negate = false;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  Mode mode = Mode::kTrinary;
};

// Reads and validates the YAML (all fields but `mode` required; resolution >
// 0; 0 <= free_thresh < occupied_thresh <= 1; origin 3 finite numbers).
// Errors: NOT_FOUND for a missing file; INVALID_ARGUMENT "<file>:<line>:
// <field>: …" for bad YAML or a missing / wrong field.
absl::StatusOr<MapServerYaml> ReadMapServerYaml(const std::string& yaml_path);

// Reads the YAML and its image and converts. Errors as above plus the image
// reader's (NOT_FOUND when the image is missing).
absl::StatusOr<OccupancyGrid> ReadMapServerMap(const std::string& yaml_path);

// Converts an image (CV_8UC1, CV_8UC3 or CV_8UC4 — alpha ignored; row 0 = top)
// with the YAML's thresholds. INVALID_ARGUMENT for an empty or other-typed image.
absl::StatusOr<OccupancyGrid> OccupancyGridFromImage(const cv::Mat& image,
                                                     const MapServerYaml& yaml);

// Reads a binary (P5) or ASCII (P2) PGM as CV_8UC1, row 0 = top. maxval != 255
// is rescaled to 0..255 (16-bit samples are big-endian). Errors: NOT_FOUND;
// INVALID_ARGUMENT naming the file (and line for header/ASCII data) for a bad
// magic, header, sample > maxval, or too few / too many samples; images above
// `max_pixels` are refused (RESOURCE_EXHAUSTED) before allocation.
absl::StatusOr<cv::Mat> ReadPgm(const std::string& path, int64_t max_pixels = int64_t{1} << 28);

// Writes a CV_8UC1 image as binary PGM (P5, maxval 255).
absl::Status WritePgm(const std::string& path, const cv::Mat& image);

struct MapSaverOptions {
  // map_saver's defaults: cells >= 65 are written occupied (0), cells in
  // [0, 25] free (254), everything else (unknown, 26..64) unknown (205).
  int occupied_min = 65;
  int free_max = 25;
};

// Writes `yaml_path` and the PGM next to it (same name, extension .pgm).
// INVALID_ARGUMENT when the grid is inconsistent (cells.size() != width *
// height, no cells, resolution <= 0, non-finite origin).
absl::Status WriteMapServerMap(const OccupancyGrid& grid, const std::string& yaml_path,
                               const MapSaverOptions& options = {});

}  // namespace signmap::datasets
