// Annotated frames for training and evaluating text detectors:
// the list file read by signmap-train-textdet, and a renderer of synthetic
// doorplate frames with ground truth (tools/train_textdet).
//
// List file: UTF-8 text, one frame per line,
//   <image path> x1 y1 x2 y2 x3 y3 x4 y4 [x1 y1 ... for the next quad] ...
// i.e. the path followed by 8 numbers per text-line quad (pixels, corners
// TL, TR, BR, BL). A line with a path and no numbers is a frame without
// text. '#' starts a comment line; blank lines are ignored. Relative paths
// are relative to the list file's folder; paths cannot contain whitespace.
//
// Thread safety: free functions without shared state.
#pragma once

#include <array>
#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace signmap::textdet {

using Quad = std::array<cv::Point2f, 4>;

struct AnnotatedFrame {
  std::string image_path;   // absolute, or relative to the current directory
  std::vector<Quad> quads;  // text lines
};

// Parses a list file. Errors: NOT_FOUND when it cannot be opened;
// INVALID_ARGUMENT "<path> line N: ..." for a malformed number or a count of
// numbers that is not a multiple of 8.
absl::StatusOr<std::vector<AnnotatedFrame>> ReadFrameList(const std::string& path);

// Writes frames as a list file (paths written as given).
absl::Status WriteFrameList(const std::string& path, const std::vector<AnnotatedFrame>& frames);

// A rendered frame and its text-line quads.
struct SyntheticFrame {
  cv::Mat bgr;  // CV_8UC3
  std::vector<Quad> lines;
  Quad plate;  // the plate's outer corners
};

struct SyntheticFrameOptions {
  int width_px = 640;
  int height_px = 480;
  // Folder with DejaVu fonts (Sans, Sans-Bold, Serif, SansCondensed).
  std::string font_dir = "/usr/share/fonts/truetype/dejavu/";
};

// A doorplate (room number, often an occupant name; dark text on a light
// plate or the reverse; border or not) at a random position, size (text
// 10-50 px tall) and mild perspective on a random textured wall with
// distractors (door edge and handle, skirting, a striped poster, a light
// switch), blurred and noisy. Deterministic for a seed.
SyntheticFrame RenderSyntheticFrame(uint64_t seed, const SyntheticFrameOptions& options = {});

}  // namespace signmap::textdet
