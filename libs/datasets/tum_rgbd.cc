#include "libs/datasets/tum_rgbd.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <tuple>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/datasets/text_io.h"

namespace signmap::datasets {
namespace {

absl::StatusOr<cv::Mat> ReadImage(const std::string& path, int flags) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return absl::NotFoundError(absl::StrCat(path, ": no such image file"));
  }
  cv::Mat image;
  try {
    image = cv::imread(path, flags);
  } catch (const cv::Exception& e) {
    // OpenCV throws on some corrupt headers (e.g. absurd sizes); report, never crash.
    return absl::DataLossError(absl::StrCat(path, ": cannot decode image: ", e.what()));
  }
  if (image.empty()) return absl::DataLossError(absl::StrCat(path, ": cannot decode image"));
  return image;
}

}  // namespace

absl::StatusOr<std::vector<TumImageEntry>> ReadTumImageList(const std::string& path) {
  ASSIGN_OR_RETURN(const std::string content, ReadFileToString(path));
  const std::string folder = DirName(path);
  std::vector<TumImageEntry> entries;
  for (const TextLine& line : SplitLines(content)) {
    const auto fields = SplitWhitespace(line.text);
    if (fields.empty() || fields.front().front() == '#') continue;
    if (fields.size() != 2) {
      return ParseError(
          path, line.number, "",
          absl::StrCat("expected 2 fields (timestamp filename), got ", fields.size()));
    }
    TumImageEntry entry;
    ASSIGN_OR_RETURN(entry.stamp_s, ParseFiniteDouble(fields[0], path, line.number, "timestamp"));
    entry.path = JoinPath(folder, std::string(fields[1]));
    entries.push_back(std::move(entry));
  }
  return entries;
}

std::vector<std::pair<size_t, size_t>> AssociateStamps(const std::vector<double>& a,
                                                       const std::vector<double>& b,
                                                       double max_dt_s) {
  // Candidates come from a window in sorted b, so this is O(n log n) rather
  // than associate.py's O(n m); the greedy choice is the same.
  std::vector<size_t> b_order(b.size());
  for (size_t j = 0; j < b.size(); ++j) b_order[j] = j;
  std::sort(b_order.begin(), b_order.end(), [&](size_t l, size_t r) { return b[l] < b[r]; });
  std::vector<double> b_sorted(b.size());
  for (size_t j = 0; j < b.size(); ++j) b_sorted[j] = b[b_order[j]];

  std::vector<std::tuple<double, size_t, size_t>> candidates;  // |Δt|, i, j
  for (size_t i = 0; i < a.size(); ++i) {
    auto it = std::lower_bound(b_sorted.begin(), b_sorted.end(), a[i] - max_dt_s);
    for (; it != b_sorted.end() && *it <= a[i] + max_dt_s; ++it) {
      const double dt = std::abs(*it - a[i]);
      if (dt < max_dt_s) {
        candidates.emplace_back(dt, i, b_order[static_cast<size_t>(it - b_sorted.begin())]);
      }
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<bool> used_a(a.size(), false), used_b(b.size(), false);
  std::vector<std::pair<size_t, size_t>> matches;
  for (const auto& [dt, i, j] : candidates) {
    if (used_a[i] || used_b[j]) continue;
    used_a[i] = used_b[j] = true;
    matches.emplace_back(i, j);
  }
  std::sort(matches.begin(), matches.end(),
            [&](const auto& l, const auto& r) { return a[l.first] < a[r.first]; });
  return matches;
}

std::optional<size_t> NearestStamp(const std::vector<double>& sorted_stamps, double stamp_s,
                                   double max_dt_s) {
  const auto it = std::lower_bound(sorted_stamps.begin(), sorted_stamps.end(), stamp_s);
  std::optional<size_t> best;
  double best_dt = std::numeric_limits<double>::infinity();
  for (auto candidate : {it, it == sorted_stamps.begin() ? it : it - 1}) {
    if (candidate == sorted_stamps.end()) continue;
    const double dt = std::abs(*candidate - stamp_s);
    if (dt < best_dt) {
      best_dt = dt;
      best = static_cast<size_t>(candidate - sorted_stamps.begin());
    }
  }
  if (!best || best_dt >= max_dt_s) return std::nullopt;
  return best;
}

absl::StatusOr<TumRgbdSequence> ReadTumRgbdSequence(const std::string& folder,
                                                    const TumRgbdOptions& options) {
  if (!(options.max_dt_s > 0.0) || !(options.depth_scale_per_m > 0.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("TumRgbdOptions: max_dt_s (", options.max_dt_s, ") and depth_scale_per_m (",
                     options.depth_scale_per_m, ") must be positive"));
  }
  TumRgbdSequence sequence;
  sequence.folder = folder;
  sequence.depth_scale_per_m = options.depth_scale_per_m;
  ASSIGN_OR_RETURN(sequence.rgb, ReadTumImageList(JoinPath(folder, "rgb.txt")));
  ASSIGN_OR_RETURN(sequence.depth, ReadTumImageList(JoinPath(folder, "depth.txt")));
  const std::string groundtruth_path = JoinPath(folder, "groundtruth.txt");
  std::error_code ec;
  if (std::filesystem::exists(groundtruth_path, ec)) {
    ASSIGN_OR_RETURN(sequence.groundtruth, ReadTumTrajectory(groundtruth_path));
  }

  std::vector<double> rgb_stamps, depth_stamps, gt_stamps;
  for (const auto& e : sequence.rgb) rgb_stamps.push_back(e.stamp_s);
  for (const auto& e : sequence.depth) depth_stamps.push_back(e.stamp_s);
  // ReadTumTrajectory enforces increasing stamps, so gt_stamps is sorted.
  for (const auto& p : sequence.groundtruth) gt_stamps.push_back(p.stamp_s);

  for (const auto& [i, j] : AssociateStamps(rgb_stamps, depth_stamps, options.max_dt_s)) {
    TumRgbdFrame frame;
    frame.rgb_stamp_s = sequence.rgb[i].stamp_s;
    frame.rgb_path = sequence.rgb[i].path;
    frame.depth_stamp_s = sequence.depth[j].stamp_s;
    frame.depth_path = sequence.depth[j].path;
    if (const auto k = NearestStamp(gt_stamps, frame.rgb_stamp_s, options.max_dt_s)) {
      frame.groundtruth = sequence.groundtruth[*k];
    }
    if (options.require_groundtruth && !frame.groundtruth) continue;
    sequence.frames.push_back(std::move(frame));
  }
  return sequence;
}

absl::StatusOr<cv::Mat> LoadRgb(const TumRgbdFrame& frame) {
  ASSIGN_OR_RETURN(cv::Mat image, ReadImage(frame.rgb_path, cv::IMREAD_COLOR));
  return image;
}

absl::StatusOr<cv::Mat> LoadDepthRaw(const TumRgbdFrame& frame) {
  ASSIGN_OR_RETURN(cv::Mat depth, ReadImage(frame.depth_path, cv::IMREAD_ANYDEPTH));
  if (depth.type() != CV_16UC1) {
    return absl::InvalidArgumentError(absl::StrCat(
        frame.depth_path, ": expected a 16-bit single-channel depth PNG, got type ", depth.type()));
  }
  return depth;
}

absl::StatusOr<cv::Mat> LoadDepthMeters(const TumRgbdFrame& frame, double depth_scale_per_m) {
  if (!(depth_scale_per_m > 0.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("depth_scale_per_m must be positive, got ", depth_scale_per_m));
  }
  ASSIGN_OR_RETURN(const cv::Mat raw, LoadDepthRaw(frame));
  cv::Mat meters;
  raw.convertTo(meters, CV_32F, 1.0 / depth_scale_per_m);
  meters.setTo(std::numeric_limits<float>::quiet_NaN(), raw == 0);
  return meters;
}

}  // namespace signmap::datasets
