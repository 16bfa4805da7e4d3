// Detection and timing metrics of the OCR evaluation (the recognition
// metrics are libs/text/metrics.h).
//
// Detection matching (documented in the report):
//   * a detection and a ground-truth box match when the IoU of their
//     quadrilaterals (polygon intersection / union) is >= iou_threshold
//     (0.5, the ICDAR / PASCAL convention);
//   * matching is one-to-one and greedy by decreasing IoU, so a second box
//     on the same line is a false positive;
//   * an unmatched detection that lies mostly (>= 50 % of its area) on a
//     "don't care" region (a plate mostly out of view, ICDAR "###") is
//     ignored: neither a true nor a false positive.
//   precision = TP / (detections - ignored), recall = TP / ground truth,
//   F1 = 2PR / (P + R).
//
// Thread safety: pure functions and value types.
#pragma once

#include <array>
#include <opencv2/core/types.hpp>
#include <string>
#include <vector>

namespace signmap::eval {

using EvalQuad = std::array<cv::Point2f, 4>;

// Area of the convex hull of q [px²].
double QuadArea(const EvalQuad& q);
// IoU of the convex hulls of a and b, in [0, 1]; 0 for degenerate quads.
double QuadIoU(const EvalQuad& a, const EvalQuad& b);
// Intersection area / area of a, in [0, 1].
double QuadCoverage(const EvalQuad& a, const EvalQuad& b);

struct MatchResult {
  // Per detection: the matched ground-truth index, kFalsePositive or kIgnored.
  static constexpr int kFalsePositive = -1;
  static constexpr int kIgnored = -2;
  std::vector<int> detection_to_truth;
  // Per ground-truth box: the matched detection or -1.
  std::vector<int> truth_to_detection;
  int true_positives = 0;
  int false_positives = 0;
  int ignored = 0;
  int false_negatives = 0;
};

MatchResult MatchDetections(const std::vector<EvalQuad>& detections,
                            const std::vector<EvalQuad>& truth,
                            const std::vector<EvalQuad>& dont_care, double iou_threshold = 0.5);

// Totals over frames for one detector.
struct DetectionTally {
  int frames = 0;
  long long boxes = 0;  // all detections, ignored included
  long long true_positives = 0;
  long long false_positives = 0;
  long long ignored = 0;
  long long truth = 0;
  std::vector<double> ms;  // per frame

  void Add(const MatchResult& m, double frame_ms);
  double BoxesPerFrame() const { return frames > 0 ? double(boxes) / frames : 0.0; }
  double Precision() const;
  double Recall() const;
  double F1() const;
};

// Order statistics of a sample (copies and sorts); 0 for an empty sample.
double Median(std::vector<double> v);
double Percentile(std::vector<double> v, double p);  // p in [0, 100], nearest rank
double Mean(const std::vector<double>& v);

// Only the ASCII digits of s ("Room 5l2" -> "52").
std::string DigitsOf(const std::string& s);
// Trims blanks, collapses inner whitespace runs (incl. line breaks, form
// feeds) to one space.
std::string CollapseWhitespace(const std::string& s);

}  // namespace signmap::eval
