// Reader for a TUM RGB-D benchmark sequence folder
// (https://cvg.cit.tum.de/data/datasets/rgbd-dataset/file_formats):
//
//   <folder>/rgb.txt          "timestamp filename" per line, '#' comments
//   <folder>/depth.txt        same, depth PNGs (16-bit, metres = value / 5000)
//   <folder>/groundtruth.txt  TUM trajectory (see trajectory_io.h), optional
//
// Frames are associated like the benchmark's associate.py: every (rgb, depth)
// pair with |Δt| < max_dt is a candidate, candidates are taken in order of
// increasing |Δt|, each rgb and each depth stamp is used at most once. Ground
// truth is then looked up as the nearest pose to the rgb stamp within max_dt.
// Images are not loaded by the reader; LoadRgb / LoadDepth* read them lazily by
// path so a sequence of thousands of frames costs a few hundred KB.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/datasets/trajectory_io.h"

namespace signmap::datasets {

// One "timestamp filename" entry of rgb.txt / depth.txt.
struct TumImageEntry {
  double stamp_s = 0.0;
  std::string path;  // absolute or relative to the working directory (folder joined)
};

// An associated frame: an rgb image, its depth image and, when available, the
// ground-truth pose T_mocap_camera nearest in time to the rgb stamp.
struct TumRgbdFrame {
  double rgb_stamp_s = 0.0;
  std::string rgb_path;
  double depth_stamp_s = 0.0;
  std::string depth_path;
  std::optional<StampedPose3D> groundtruth;  // empty: no pose within max_dt
};

struct TumRgbdOptions {
  // Largest |Δt| [s] accepted between associated stamps; 0.02 s is the
  // benchmark's default (associate.py --max_difference) and evo's.
  double max_dt_s = 0.02;
  // Drop frames with no ground-truth pose within max_dt_s. False keeps them
  // with an empty `groundtruth` (useful for sequences without ground truth).
  bool require_groundtruth = false;
  // Depth PNG value per metre (TUM: 5000, i.e. 0.2 mm per unit).
  double depth_scale_per_m = 5000.0;
};

struct TumRgbdSequence {
  std::string folder;
  std::vector<TumImageEntry> rgb;          // rgb.txt in file order
  std::vector<TumImageEntry> depth;        // depth.txt in file order
  std::vector<StampedPose3D> groundtruth;  // empty when groundtruth.txt is absent
  std::vector<TumRgbdFrame> frames;        // associated, sorted by rgb stamp
  double depth_scale_per_m = 5000.0;       // copied from the options for LoadDepthMeters
};

// Reads rgb.txt, depth.txt and (if present) groundtruth.txt of `folder` and
// associates them. Image files are not opened. Errors: NOT_FOUND when rgb.txt
// or depth.txt is missing; INVALID_ARGUMENT "<file>:<line>: <field>: ..." for
// a malformed line; INVALID_ARGUMENT for non-positive max_dt_s / depth scale.
absl::StatusOr<TumRgbdSequence> ReadTumRgbdSequence(const std::string& folder,
                                                    const TumRgbdOptions& options = {});

// Reads a "timestamp filename" list; relative file names are joined to the
// list's folder. Errors as above.
absl::StatusOr<std::vector<TumImageEntry>> ReadTumImageList(const std::string& path);

// Associates two sorted-or-unsorted stamp lists as associate.py does (see the
// file comment); returns index pairs (into a, into b) sorted by a's stamp.
std::vector<std::pair<size_t, size_t>> AssociateStamps(const std::vector<double>& a,
                                                       const std::vector<double>& b,
                                                       double max_dt_s);

// Index of the entry of `sorted_stamps` nearest to `stamp_s` if it is within
// max_dt_s, else nullopt. `sorted_stamps` must be sorted ascending.
std::optional<size_t> NearestStamp(const std::vector<double>& sorted_stamps, double stamp_s,
                                   double max_dt_s);

// Loads the colour image: CV_8UC3, BGR. NOT_FOUND for a missing file,
// DATA_LOSS when it does not decode.
absl::StatusOr<cv::Mat> LoadRgb(const TumRgbdFrame& frame);

// Loads the raw depth PNG: CV_16UC1, 0 = no measurement.
absl::StatusOr<cv::Mat> LoadDepthRaw(const TumRgbdFrame& frame);

// Loads depth in metres: CV_32FC1, value / depth_scale_per_m; pixels without a
// measurement (raw 0) are NaN (REP-118 convention for float depth images).
absl::StatusOr<cv::Mat> LoadDepthMeters(const TumRgbdFrame& frame,
                                        double depth_scale_per_m = 5000.0);

}  // namespace signmap::datasets
